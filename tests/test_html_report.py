"""The run page (executive.views.html_report) and the pictures it embeds.

Real runs of the paper's scenarios feed the page; headless Chromium renders
it and the screenshot is decoded (zlib + struct + numpy, no Pillow) to check
that a person would see something: not a blank page, the verdict's colour,
the timeline's bars.
"""

from __future__ import annotations

import base64
import copy
import dataclasses
import html
import json
import re
import shutil
import struct
import subprocess
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from executive.errors import InputError
from executive.inputs.recipe import load_recipe
from executive.runner import RunOptions, RunResult, run_recipe
from executive.views.html_report import main_report, render_html, timeline_svg, write_html

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")
SAFE_GREEN = (0x1A, 0x7F, 0x37)
UNSAFE_RED = (0xCF, 0x22, 0x2E)
APPROACH_BLUE = (0x6B, 0xAE, 0xD6)  # the first phase of every fetch/cut: a wide bar


def _run(name: str, snapshots: Path | None = None, **replace: Any) -> RunResult:
    recipe = load_recipe(ROOT / "recipes" / f"{name}.yaml")
    if replace:
        recipe = dataclasses.replace(recipe, **replace)
    lines: list[str] = []
    return run_recipe(recipe, RunOptions(echo=lines.append, keyboard=False, signals=False,
                                         snapshots=snapshots))


@pytest.fixture(scope="module")
def aborted(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], Path]:
    """Scenario 2 (cut the onion, abort while carrying the knife) with pictures."""
    assert shutil.which("dot"), "Graphviz's dot draws the tree pictures: apt-get install graphviz"
    snapshots = tmp_path_factory.mktemp("snaps")
    result = _run("paper_cut_onion", snapshots)
    assert result.exit_code == 0 and result.report["safe"] is True
    return result.report, snapshots


@pytest.fixture(scope="module")
def dropped() -> dict[str, Any]:
    """Scenario 1 dropped while carrying the bowl: the kitchen is left unsafe."""
    recipe = load_recipe(ROOT / "recipes" / "paper_fetch_bowl.yaml")
    assert recipe.abort is not None
    result = _run("paper_fetch_bowl", abort=dataclasses.replace(recipe.abort, kind="drop"))
    assert result.report["outcome"] == "dropped" and result.report["safe"] is False
    return result.report


# ---------------------------------------------------------------- PNG decoding

def decode_png(data: bytes) -> np.ndarray:
    """8-bit non-interlaced PNG → (height, width, channels) array; checks every CRC."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, header = 8, [], None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        tag, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        assert zlib.crc32(tag + body) & 0xFFFFFFFF == crc, f"bad CRC in {tag!r}"
        if tag == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif tag == b"IDAT":
            idat.append(body)
        elif tag == b"IEND":
            break
        pos += 12 + n
    assert header is not None, "no IHDR"
    width, height, depth, colour, _, _, interlace = header
    if colour == 3:  # palette (Graphviz's gd renderer): expand through PLTE
        raise AssertionError("palette PNGs are not expected here")
    assert depth == 8 and interlace == 0 and colour in (0, 2, 4, 6), header
    bpp = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    stride = width * bpp
    raw = zlib.decompress(b"".join(idat))
    assert len(raw) == height * (stride + 1), "IDAT does not hold width x height pixels"
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        row = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        if kind == 0:
            cur = row
        elif kind == 1:  # Sub: a running sum per channel
            cur = np.cumsum(row.reshape(width, bpp), axis=0).reshape(-1) & 0xFF
        elif kind == 2:  # Up
            cur = (row + prev) & 0xFF
        elif kind in (3, 4):  # Average, Paeth: sequential along the row
            line, up = row.tolist(), prev.tolist()
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = up[i]
                if kind == 3:
                    line[i] = (line[i] + ((a + b) >> 1)) & 0xFF
                    continue
                c = up[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)
                           ) & 0xFF
            cur = np.array(line, dtype=np.int32)
        else:
            raise AssertionError(f"bad filter type {kind} in row {y}")
        out[y] = cur
        prev = cur
    return out.reshape(height, width, bpp)


def _rgb(image: np.ndarray) -> np.ndarray:
    if image.shape[2] >= 3:
        return image[..., :3].reshape(-1, 3)
    return np.repeat(image[..., :1], 3, axis=2).reshape(-1, 3)


def _distinct_colours(image: np.ndarray) -> int:
    rgb = _rgb(image).astype(np.uint32)
    return len(np.unique(rgb[:, 0] << 16 | rgb[:, 1] << 8 | rgb[:, 2]))


def _pixels_near(image: np.ndarray, colour: tuple[int, int, int], tolerance: int = 6) -> int:
    diff = np.abs(_rgb(image).astype(np.int32) - np.array(colour, dtype=np.int32))
    return int((diff.max(axis=1) <= tolerance).sum())


# ---------------------------------------------------------------- the page

def _images(page: str) -> list[str]:
    return re.findall(r"<img\b[^>]*\bsrc='([^']*)'", page)


def test_page_is_one_self_contained_file(aborted: tuple[dict[str, Any], Path],
                                         tmp_path: Path) -> None:
    report, snapshots = aborted
    out = write_html(report, tmp_path / "sub" / "run.html", snapshots)
    assert out == tmp_path / "sub" / "run.html" and out.is_file()
    page = out.read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>")
    assert "Content-Security-Policy" in page and "default-src 'none'" in page
    for forbidden in ("<script", "<link", "@import", "<iframe", "<object"):
        assert forbidden not in page.lower(), forbidden
    # every src/href and CSS url() is a data URI or an in-page anchor: no fetches
    for attr in re.findall(r"""\b(?:src|href)\s*=\s*["']?([^"' >]*)""", page):
        assert attr.startswith(("data:", "#")), attr
    assert "url(" not in page
    images = _images(page)
    cameras = [i for i in images if i.startswith("data:image/png")]
    trees = [i for i in images if i.startswith("data:image/svg+xml")]
    assert len(cameras) == 3, "start, abort and end camera images"
    assert len(trees) == len(report["tree_snapshots"]) == 5
    for uri in images:
        body = base64.b64decode(uri.split(",", 1)[1], validate=True)
        if uri.startswith("data:image/png"):
            assert decode_png(body).shape == (360, 480, 3)
        else:
            assert ET.fromstring(body).tag.endswith("svg")
    assert len(page) < 2_000_000


def test_page_shows_verdict_timeline_classification_problem_plan_timings(
        aborted: tuple[dict[str, Any], Path]) -> None:
    report, snapshots = aborted
    page = render_html(report, snapshots)
    assert "class=\"verdict safe\"" in page and ">SAFE<" in page
    abort = report["abort"]
    assert f"abort (script) at tick {abort['requested_tick']}" in page
    assert "step 1. cut onion with cookingKnife" in page
    assert "cleanup (plan actions)" in page and "replanning" in page
    for _, _, phase in report["phases"]:
        assert f">{phase}</span>" in page, f"phase {phase} missing from the legend"
    for name, c in report["classification"].items():
        row = re.search(rf"<tr><td><code>{re.escape(name)}</code></td>(.*?)</tr>", page)
        assert row, f"{name} has no classification row"
        assert c["type"] in row.group(1) and c["source"] in row.group(1)
        assert html.escape(c.get("evidence", "")) in row.group(1)
    assert "<details><summary>the PDDL problem" in page
    assert "(define (problem" in page  # parentheses need no escaping; < and & would be
    for name, args in report["plan"]:
        assert f"<code>({' '.join([name, *args])})</code>" in page
    for key in report["timings_ms"]:
        assert f"<td><code>{key}</code></td>" in page
    assert "tree at cleanup inserted" in page
    assert "when the abort landed" in page and "at the end" in page


def test_timeline_is_valid_svg_with_lanes_and_the_abort_marked(
        aborted: tuple[dict[str, Any], Path]) -> None:
    report, _ = aborted
    svg = ET.fromstring(timeline_svg(report, width=1000))
    ns = "{http://www.w3.org/2000/svg}"
    rects = svg.findall(f"{ns}rect")
    step_phases = [p for p in report["phases"] if p[1] is not None]
    cleanup_phases = [p for p in report["phases"] if p[1] is None]
    titles = [r.find(f"{ns}title").text for r in rects]  # type: ignore[union-attr]
    assert len([t for t in titles if t.startswith("step ")]) == len(report["steps"])
    assert len(rects) == len(step_phases) + len(cleanup_phases) + len(report["steps"]) + 1
    abort_lines = [ln for ln in svg.findall(f"{ns}line") if ln.get("stroke") == "#cf222e"]
    assert len(abort_lines) == 1
    x = float(abort_lines[0].get("x1", "0"))
    expected = 230 + report["abort"]["requested_tick"] / report["ticks"] * (1000 - 230 - 16)
    assert abs(x - expected) < 1.0
    # bars of one lane do not overlap and follow the phase order
    cleanup = [r for r, t in zip(rects, titles, strict=True)
               if t.split(":")[0] in {p[2] for p in cleanup_phases}
               and float(r.get("x", "0")) >= x]
    xs = [float(r.get("x", "0")) for r in cleanup]
    assert xs == sorted(xs)


def test_plan_explanations_are_shown_beside_their_actions(
        aborted: tuple[dict[str, Any], Path]) -> None:
    report = copy.deepcopy(aborted[0])
    report["plan_explanations"] = [f"because <reason {i}> & more" for i in
                                   range(len(report["plan"]))]
    page = render_html(report)
    for i, (name, args) in enumerate(report["plan"]):
        action = " ".join([name, *args])
        assert (f"<li><code>({action})</code><span class='why'>because &lt;reason {i}&gt; "
                "&amp; more</span></li>") in page


def test_unsafe_run_gets_a_red_verdict_with_its_violations(dropped: dict[str, Any]) -> None:
    page = render_html(dropped)
    assert "class=\"verdict unsafe\"" in page and ">NOT SAFE<" in page
    for violation in dropped["violations"]:
        assert f"<li>{violation}</li>" in page
    assert "no pictures" in page  # without --snapshots the page says how to get them


def test_everything_from_the_report_is_escaped() -> None:
    evil = "<script>alert('x')</script>\"><img src=x onerror=alert(1)>&amp;"
    report = {
        "recipe": evil, "outcome": "aborted", "safe": False, "violations": [evil],
        "abort": {"source": evil, "kind": "abort", "requested_tick": 3, "preempted_tick": 3,
                  "during_step": 1},
        "classification": {evil: {"kind": evil, "type": evil, "source": evil,
                                  "evidence": evil}},
        "scope": [evil], "problem_pddl": evil, "plan": [[evil, [evil]]],
        "plan_explanations": [evil], "timings_ms": {evil: 1.0},
        "final_state": {"robot": {"at": evil, "left": evil, "right": None},
                        "items": {evil: {"at": evil, "type": evil, "held_by": evil}},
                        "fixtures": {evil: {"open": True, "on": None}}},
        "steps": [{"index": 1, "step": evil, "status": evil, "started_tick": 1,
                   "ended_tick": 3}],
        "events": [[3, evil]], "phases": [[1, 1, evil], [4, None, evil]],
        "nested_requests": [{"kind": evil, "source": evil, "requested_tick": 5}],
        "ticks": 10, "log": [evil], "scene": evil, "domain": evil,
    }
    page = render_html(report)
    assert "<script" not in page and "<img" not in page  # no tag survives
    assert evil not in page
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt;" in page
    ET.fromstring(timeline_svg(report))  # still well-formed with hostile names


def test_a_report_with_only_the_required_keys_still_renders() -> None:
    report = {"recipe": "r", "outcome": "completed", "safe": True, "violations": [],
              "classification": {}, "scope": [], "ticks": 0, "timings_ms": {},
              "final_state": {"robot": {"left": None, "right": None}, "items": {},
                              "fixtures": {}}}
    page = render_html(report)
    assert ">SAFE<" in page and "no phases recorded" in page
    ET.fromstring(timeline_svg(report))


def test_main_report_writes_the_page_and_rejects_bad_input(
        aborted: tuple[dict[str, Any], Path], tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    report, snapshots = aborted
    source = tmp_path / "report.json"
    source.write_text(json.dumps(report, indent=2), encoding="utf-8")
    out = tmp_path / "page.html"
    assert main_report(source, out, snapshots) == 0
    assert out.is_file() and str(out) in capsys.readouterr().out
    assert main_report(source, tmp_path / "no-pictures.html", None) == 0
    broken = tmp_path / "broken.json"
    broken.write_text('{\n  "recipe": "x",\n  oops\n}\n', encoding="utf-8")
    with pytest.raises(InputError) as err:
        main_report(broken, out, None)
    assert err.value.problems[0].startswith(f"{broken}:3: not a JSON run report")
    with pytest.raises(InputError) as err:
        main_report(tmp_path / "missing.json", out, None)
    assert err.value.problems[0].startswith(f"{tmp_path / 'missing.json'}:1: cannot read")
    listed = tmp_path / "list.json"
    listed.write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(InputError, match="a run report is a JSON object"):
        main_report(listed, out, None)
    with pytest.raises(InputError, match="--snapshots wants the folder"):
        main_report(source, out, tmp_path / "nowhere")


# ---------------------------------------------------------------- Chromium

def _chromium() -> str:
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    pytest.fail("headless Chromium renders the run page in this test; install it: "
                "apt-get install -y chromium  (Debian; .ci/run should do it)")


def _screenshot(page: Path, out: Path, profile: Path) -> np.ndarray:
    command = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
               "--no-first-run", "--disable-background-networking", "--disable-component-update",
               "--disable-sync", "--hide-scrollbars", f"--user-data-dir={profile}",
               f"--screenshot={out}", "--window-size=1280,2000", page.as_uri()]
    done = subprocess.run(command, capture_output=True, timeout=120, check=False)
    assert done.returncode == 0 and out.is_file(), done.stderr.decode(errors="replace")[-2000:]
    return decode_png(out.read_bytes())


def test_page_renders_in_headless_chromium(aborted: tuple[dict[str, Any], Path],
                                           dropped: dict[str, Any], tmp_path: Path) -> None:
    report, snapshots = aborted
    safe_page = write_html(report, tmp_path / "safe.html", snapshots)
    unsafe_page = write_html(dropped, tmp_path / "unsafe.html")
    safe = _screenshot(safe_page, tmp_path / "safe.png", tmp_path / "profile")
    unsafe = _screenshot(unsafe_page, tmp_path / "unsafe.png", tmp_path / "profile")
    for shot in (safe, unsafe):
        assert shot.shape[:2] == (2000, 1280)
        rgb = _rgb(shot)
        not_white = float((rgb.min(axis=1) < 245).mean())
        assert not_white > 0.03, f"the page looks blank ({not_white:.1%} non-white)"
        assert _distinct_colours(shot) > 100
    # the verdict banner, big and in its colour
    assert _pixels_near(safe, SAFE_GREEN) > 30_000
    assert _pixels_near(unsafe, UNSAFE_RED) > 30_000
    assert _pixels_near(safe, UNSAFE_RED) < 5_000  # only the thin abort line is red
    # the timeline's bars were drawn (the approach phase's colour), camera pictures too
    assert _pixels_near(safe, APPROACH_BLUE, tolerance=2) > 500
    assert _distinct_colours(safe) > _distinct_colours(unsafe)


# ---------------------------------------------------------------- the pictures

def test_pictures_are_valid_sensible_and_change_from_abort_to_end(
        aborted: tuple[dict[str, Any], Path]) -> None:
    report, snapshots = aborted
    svgs = {}
    for stem in ("02-abort-landed", "05-end"):
        png = decode_png((snapshots / f"{stem}.png").read_bytes())
        assert png.shape[1] > 400 and png.shape[0] > 200
        assert _distinct_colours(png) > 8  # filled, coloured nodes and text
        svg_text = (snapshots / f"{stem}.svg").read_text(encoding="utf-8")
        svg = ET.fromstring(svg_text.encode("utf-8"))
        assert svg.tag.endswith("svg")
        width = float(re.sub(r"[a-z]+$", "", svg.get("width", "0")))
        height = float(re.sub(r"[a-z]+$", "", svg.get("height", "0")))
        assert 300 < width < 5000 and 150 < height < 3000, (width, height)
        assert len(svg_text) < 200_000
        # the node labels as drawn (Graphviz writes "-" as &#45;: read the parsed text)
        svgs[stem] = "\n".join(t.text or "" for t in svg.iter() if t.tag.endswith("text"))
    abort, end = svgs["02-abort-landed"], svgs["05-end"]
    assert abort != end
    assert "carry to onion" in abort and "[running]" in abort
    actions = [f"({' '.join([name, *args])})" for name, args in report["plan"]]
    assert actions, "scenario 2 plans a cleanup"
    for action in actions:  # Graphviz writes each plan action as its subtree's label
        assert action not in abort, "no cleanup in the tree when the abort lands"
        assert action in end, f"{action} missing from the tree at the end"
    assert "verify safe" in end and "[running]" not in end
    cameras = {name: decode_png((snapshots / f"kitchen-{name}.png").read_bytes()).astype(int)
               for name in ("start", "abort", "end")}
    for name, image in cameras.items():
        assert image.shape == (360, 480, 3)
        assert _distinct_colours(image.astype(np.uint8)) > 20, f"kitchen-{name} looks blank"
    changed = np.abs(cameras["abort"] - cameras["end"]).max(axis=2) > 30
    # Abe is a head and two hands, about a hundred pixels in this view of the whole room
    assert changed.mean() > 0.0005, "the robot moved between the abort and the end"


def test_page_shows_the_lifecycle_and_the_reason() -> None:
    report = {"recipe": "r", "outcome": "aborted", "safe": True, "violations": [],
              "reason": {"code": "abort_requested", "message": "aborted by socket at tick 9"},
              "reasons": [{"code": "abort_requested", "message": "aborted by socket at tick 9"}],
              "lifecycle": [{"tick": 9, "state": "stopping", "request": "abort", "ms": 1.0},
                            {"tick": 12, "state": "stopped", "request": "abort", "ms": 5.0}]}
    page = render_html(report)
    assert "<code>abort_requested</code>: aborted by socket at tick 9" in page
    assert page.index("<b>stopping</b>") < page.index("<b>stopped</b>")
