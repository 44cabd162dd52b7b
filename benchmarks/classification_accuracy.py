"""How well kinds are typed: accuracy on name lists, the share of each source, timings.

    python benchmarks/classification_accuracy.py [--json]

Lists in benchmarks/data/, each `kind TAB expected type`: AbeSim's own
object kinds (`abesim_kinds.tsv`), other simulators' snake_case category
names (`other_simulators.tsv`, written before the rules, though the rules
were then corrected on its misses), and two held-out lists of such names,
each written before the rules it measures were last changed and measured
once (`held_out.tsv`, whose misses then suggested two general fixes, and
`held_out_2.tsv`, measured after them), and a development list written
with the compound rules and checked against while they were made
(`dev_more.tsv`: its figure is a fit, not a held-out measure), and
`held_out_3.tsv`, written blind (without the code or the other lists) and
measured once before and once after the compound rules, whose misses then
made the waste and fixture rules (so its figure is now a fit too), and
`held_out_4.tsv`, written blind and measured twice, whose misses then made the
agent-noun, building-part, staple and newer-food rules (a fit now too; its
`coffee_grinder` says device where `held_out.tsv` says utensil), and
`held_out_5.tsv`, written blind and measured once before and once after
those rules (79.5% and 87.2%), whose misses then made the fifth round of rules
(food shapes, dry seeds and ground spices, plant-only produce, appliance and
cleaning -er nouns, presses, scales, building fittings, jars, closures), so its
figure is now a fit too, not a measure of names never seen, and
`held_out_6.tsv`, written blind (its writer saw neither the code nor the
lists, and the fifth round's writer never saw it) and measured once with
those rules: 96.9% (155/160), the honest figure for names never seen. Each kind is
classified as a kind (`Classifier.classify`, no scene properties), in a
fresh process for the cold start-up figure. `measure()` returns the figures
for other tools (the executive's bench).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "benchmarks" / "data"
LISTS = {
    "abesim": DATA / "abesim_kinds.tsv",
    "other_simulators": DATA / "other_simulators.tsv",
    "held_out": DATA / "held_out.tsv",
    "held_out_2": DATA / "held_out_2.tsv",
    "held_out_3": DATA / "held_out_3.tsv",
    "held_out_4": DATA / "held_out_4.tsv",
    "held_out_5": DATA / "held_out_5.tsv",
    "held_out_6": DATA / "held_out_6.tsv",
    "dev_more": DATA / "dev_more.tsv",
}

# A fresh interpreter: import, read the index, classify a 40-item scene.
_COLD = """
import time
t0 = time.perf_counter()
from ontology_client import Classifier
c = Classifier()
c.classify_items({f"i{n}": (k, None) for n, k in enumerate(KINDS)})
print((time.perf_counter() - t0) * 1000)
"""


def read_list(path: Path) -> dict[str, str]:
    """`{kind: expected type}` from a `kind TAB type` file (`#` comments)."""
    out: dict[str, str] = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip() and not line.startswith("#"):
            kind, expected = line.split("\t")
            out[kind] = expected
    return out


def accuracy(expected: dict[str, str]) -> dict[str, Any]:
    """Correct share, share by source, and the misses of one list."""
    from ontology_client import Classifier

    decided = Classifier().classify_many(list(expected))
    misses = [
        {"kind": k, "expected": t, "got": decided[k].type, "source": decided[k].source,
         "evidence": decided[k].evidence}
        for k, t in expected.items()
        if decided[k].type != t
    ]  # fmt: skip
    sources = Counter(c.source for c in decided.values())
    return {
        "kinds": len(expected),
        "correct": len(expected) - len(misses),
        "accuracy": round((len(expected) - len(misses)) / len(expected), 4),
        "by_source": {s: round(n / len(expected), 4) for s, n in sorted(sources.items())},
        "misses": misses,
    }


def scene_kinds(count: int = 40) -> list[str]:
    """A 40-item scene's kinds: the AbeSim items, in file order."""
    items = [k for k, t in read_list(LISTS["abesim"]).items() if t in _ITEM_TYPES]
    return items[:count]


_ITEM_TYPES = {"perishable", "nonperishable", "utensil", "vessel", "disposable"}


def timings(repeat: int = 5) -> dict[str, float]:
    """Warm: a fresh Classifier over a 40-item scene once the index is read (median ms);
    cold: a new interpreter's import + index + that classification (median ms)."""
    from ontology_client import Classifier

    kinds = scene_kinds()
    items = {f"item{n}": (k, None) for n, k in enumerate(kinds)}
    Classifier().classify_items(items)  # the index read once per process
    warm = []
    for _ in range(repeat):
        start = time.perf_counter()
        Classifier().classify_items(items)
        warm.append((time.perf_counter() - start) * 1000)
    code = _COLD.replace("KINDS", repr(kinds))
    cold = []
    for _ in range(repeat):
        out = subprocess.run(
            [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
        )
        cold.append(float(out.stdout.strip()))
    return {
        "scene_items": len(kinds),
        "warm_scene_ms": round(sorted(warm)[len(warm) // 2], 2),
        "cold_start_ms": round(sorted(cold)[len(cold) // 2], 1),
    }


def measure(repeat: int = 5) -> dict[str, Any]:
    """Every figure of this benchmark, as one JSON-ready dictionary."""
    return {
        "lists": {name: accuracy(read_list(path)) for name, path in LISTS.items()},
        "timings": timings(repeat),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="classification accuracy and timings")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    figures = measure(args.repeat)
    if args.json:
        print(json.dumps(figures, indent=2))
        return 0
    for name, result in figures["lists"].items():
        shares = ", ".join(f"{s} {v:.0%}" for s, v in result["by_source"].items())
        print(f"{name}: {result['correct']}/{result['kinds']} = {result['accuracy']:.1%} "
              f"({shares})")  # fmt: skip
        for miss in result["misses"]:
            print(f"  miss {miss['kind']}: expected {miss['expected']}, got {miss['got']} "
                  f"({miss['source']}: {miss['evidence']})")  # fmt: skip
    t = figures["timings"]
    print(f"timings: {t['scene_items']}-item scene warm {t['warm_scene_ms']} ms, "
          f"cold start-up {t['cold_start_ms']} ms (import + index + classify, median)")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    raise SystemExit(main())
