"""Build the shipped WordNet data from Debian's `wordnet-base` files.

`python -m ontology_client.wordnet_build [--wordnet DIR] [--out DIR]` reads
WordNet 3.0's `data.noun`, `index.noun` and `noun.exc` and writes, into
`ontology_client/data/wordnet/`:

* `wordnet-kitchen.nt.gz`: the RDF (N-Triples, sorted lines): every noun
  synset a kitchen can meet (food, plants, artifacts, substances, natural
  objects) with its hypernyms up to `entity` (`kx:Synset`), and every sense
  of their lemmas in WordNet's order (`kx:lemma`, `kx:rank`, `kx:synset`;
  a sense in another file is a `kx:ExternalSynset`, its name and file only).
  Load it into a SPARQL server for `--ontology URL`.
* `index.tsv.gz`: the same facts as a sorted index the classifier bisects
  at run time, so no run pays for parsing RDF or JSON.
* `noun-exceptions.tsv`: irregular plurals (`knives` -> `knife`).
* `LICENSE`: WordNet's licence, as printed at the top of `data.noun`.

The output is a function of the input files only (sorted, gzip with mtime 0),
so a rebuild reproduces the committed bytes; a test checks that.
"""

from __future__ import annotations

import argparse
import gzip
import io
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote

from ontology_client.wordnet import (
    INDEX_FORMAT,
    KITCHEN_LEXFILES,
    KX,
    LEXNAMES,
    SENSE,
    WN30,
)

DEBIAN_WORDNET = Path("/usr/share/wordnet")
OUT = Path(__file__).resolve().parent / "data" / "wordnet"
RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
XSD_INTEGER = "http://www.w3.org/2001/XMLSchema#integer"


@dataclass(frozen=True)
class _Synset:
    offset: str
    lexfile: int
    words: tuple[str, ...]
    hypernyms: tuple[str, ...]


def read_data(path: Path) -> tuple[dict[str, _Synset], list[str]]:
    """Every noun synset of `data.noun`, and the licence lines of its header."""
    synsets: dict[str, _Synset] = {}
    licence: list[str] = []
    with path.open(encoding="utf-8") as lines:
        for line in lines:
            if line.startswith("  "):
                licence.append(re.sub(r"^\s+\d+ ?", "", line.rstrip()).rstrip())
                continue
            fields = line.split(" | ", 1)[0].split()
            count = int(fields[3], 16)
            words = tuple(fields[4 + 2 * i].lower() for i in range(count))
            at = 4 + 2 * count
            hypernyms: list[str] = []
            for k in range(int(fields[at])):
                symbol, offset, pos = fields[at + 1 + 4 * k : at + 4 + 4 * k]
                if symbol in ("@", "@i") and pos == "n":
                    hypernyms.append(offset)
            synsets[fields[0]] = _Synset(fields[0], int(fields[1]), words, tuple(hypernyms))
    return synsets, licence


def read_index(path: Path) -> dict[str, tuple[str, ...]]:
    """`lemma -> synset offsets`, in WordNet's sense order (most frequent first)."""
    senses: dict[str, tuple[str, ...]] = {}
    with path.open(encoding="utf-8") as lines:
        for line in lines:
            if line.startswith("  "):
                continue
            fields = line.split()
            count = int(fields[2])
            senses[fields[0]] = tuple(fields[-count:])
    return senses


def read_exceptions(path: Path) -> dict[str, tuple[str, ...]]:
    out: dict[str, tuple[str, ...]] = {}
    with path.open(encoding="utf-8") as lines:
        for line in lines:
            words = line.split()
            if len(words) >= 2:
                out[words[0]] = tuple(words[1:])
    return out


def select(synsets: dict[str, _Synset]) -> set[str]:
    """The synsets of the kitchen's lexicographer files, and all their hypernyms."""
    chosen = {o for o, s in synsets.items() if LEXNAMES[s.lexfile] in KITCHEN_LEXFILES}
    todo = list(chosen)
    while todo:
        for hyper in synsets[todo.pop()].hypernyms:
            if hyper not in chosen:
                chosen.add(hyper)
                todo.append(hyper)
    return chosen


def synset_names(synsets: dict[str, _Synset], senses: dict[str, tuple[str, ...]]) -> dict[str, str]:
    """`masher.n.02`: the synset's first word and its sense number for that word."""
    names: dict[str, str] = {}
    for offset, synset in synsets.items():
        word = synset.words[0]
        rank = senses[word].index(offset) + 1 if offset in senses.get(word, ()) else 1
        names[offset] = f"{word}.n.{rank:02d}"
    return names


def build(wordnet: Path = DEBIAN_WORDNET) -> dict[str, bytes]:
    """The output files' names and bytes."""
    synsets, licence = read_data(wordnet / "data.noun")
    senses = read_index(wordnet / "index.noun")
    exceptions = read_exceptions(wordnet / "noun.exc")
    shipped = select(synsets)
    lemmas = {w for o in shipped for w in synsets[o].words}
    lemma_senses = {w: senses[w] for w in sorted(lemmas) if w in senses}
    mentioned = shipped | {o for offs in lemma_senses.values() for o in offs}
    names = synset_names(synsets, senses)

    index_text = _index_text(synsets, shipped, mentioned, lemma_senses, names)
    rdf = "".join(sorted(_triples(synsets, shipped, mentioned, lemma_senses, names)))
    exc_text = "".join(
        f"{plural}\t{' '.join(bases)}\n"
        for plural, bases in sorted(exceptions.items())
        if any(b in lemma_senses for b in bases)
    )
    return {
        "LICENSE": ("\n".join(_trim(licence)) + "\n").encode(),
        "index.tsv.gz": _gzip(index_text.encode()),
        "wordnet-kitchen.nt.gz": _gzip(rdf.encode()),
        "noun-exceptions.tsv": exc_text.encode(),
    }


def _index_text(
    synsets: dict[str, _Synset],
    shipped: set[str],
    mentioned: set[str],
    lemma_senses: dict[str, tuple[str, ...]],
    names: dict[str, str],
) -> str:
    """A header, the sorted lemma lines, a blank line, the sorted synset lines.

    Lemma lines are `lemma TAB offsets`, synset lines `offset TAB name TAB
    lexfile TAB hypernyms` (`-` outside the shipped part); sorted bytewise so
    the reader can bisect the lines instead of parsing them all.
    """
    lemma_lines = sorted(f"{w}\t{' '.join(offs)}" for w, offs in lemma_senses.items())
    synset_lines = sorted(
        f"{o}\t{names[o]}\t{synsets[o].lexfile}\t"
        + (" ".join(synsets[o].hypernyms) if o in shipped else "-")
        for o in mentioned
    )
    header = f"# kitchen WordNet index, format {INDEX_FORMAT}; Princeton WordNet 3.0"
    return "\n".join([header, *lemma_lines, "", *synset_lines]) + "\n"


def _triples(
    synsets: dict[str, _Synset],
    shipped: set[str],
    mentioned: set[str],
    lemma_senses: dict[str, tuple[str, ...]],
    names: dict[str, str],
) -> Iterable[str]:
    for offset in mentioned:
        node = f"<{WN30}{offset}-n>"
        kind = "Synset" if offset in shipped else "ExternalSynset"
        yield f"{node} <{RDF_TYPE}> <{KX}{kind}> .\n"
        yield f"{node} <{KX}name> {_literal(names[offset])} .\n"
        yield f"{node} <{KX}lexname> {_literal(LEXNAMES[synsets[offset].lexfile])} .\n"
        if offset in shipped:
            for hyper in synsets[offset].hypernyms:
                yield f"{node} <{KX}hypernym> <{WN30}{hyper}-n> .\n"
    for lemma, offsets in lemma_senses.items():
        for rank, offset in enumerate(offsets, start=1):
            sense = f"<{SENSE}{quote(lemma, safe='')}-{rank}>"
            yield f"{sense} <{KX}lemma> {_literal(lemma)} .\n"
            yield f'{sense} <{KX}rank> "{rank}"^^<{XSD_INTEGER}> .\n'
            yield f"{sense} <{KX}synset> <{WN30}{offset}-n> .\n"


def _literal(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"')
    return f'"{escaped}"'


def _trim(lines: list[str]) -> list[str]:
    while lines and not lines[-1]:
        lines.pop()
    while lines and not lines[0]:
        lines.pop(0)
    return lines


def _gzip(data: bytes) -> bytes:
    buffer = io.BytesIO()
    with gzip.GzipFile(fileobj=buffer, mode="wb", compresslevel=9, mtime=0, filename="") as out:
        out.write(data)
    return buffer.getvalue()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--wordnet", type=Path, default=DEBIAN_WORDNET)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    if not (args.wordnet / "data.noun").is_file():
        parser.error(f"{args.wordnet}/data.noun not found (apt-get install wordnet-base)")
    args.out.mkdir(parents=True, exist_ok=True)
    for name, data in build(args.wordnet).items():
        (args.out / name).write_bytes(data)
        print(f"{args.out / name}: {len(data)} bytes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
