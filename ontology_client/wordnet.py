"""WordNet as shipped with the product: its vocabulary, and the prebuilt index.

The data (`data/wordnet/`, built by `wordnet_build` from Debian's
`wordnet-base`) holds the noun synsets a kitchen can meet and all their
hypernyms. The classifier asks two things of it: which synsets a lemma
denotes, in WordNet's sense order, and the hypernym graph above some
synsets. `WordNetIndex` answers both from `index.tsv.gz`, read once per
process on first use (about 20 ms): parsing the same facts as RDF with
rdflib takes seconds and as JSON 0.1 s, and a run's start-up must stay
well under 0.2 s. The
RDF file carries the same facts for a SPARQL server (see endpoint.py).
"""

from __future__ import annotations

import bisect
import gzip
import threading
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cache
from importlib import resources as importlib_resources
from pathlib import Path
from typing import Final

from ontology_client.errors import KnowledgeGraphError

#: Synset IRIs: Princeton's WordNet RDF naming for 3.0 (`<offset>-n`).
WN30: Final = "http://wordnet-rdf.princeton.edu/wn30/"
#: This product's few properties over WordNet (a reserved `.example` host: no lookups).
KX: Final = "http://kitchen-executive.example/wordnet#"
SENSE: Final = "http://kitchen-executive.example/wordnet/sense/"
INDEX_FORMAT: Final = 1

#: WordNet's lexicographer file names by number (the `lexnames` file Debian omits).
LEXNAMES: Final = (
    "adj.all", "adj.pert", "adv.all", "noun.Tops", "noun.act", "noun.animal",
    "noun.artifact", "noun.attribute", "noun.body", "noun.cognition",
    "noun.communication", "noun.event", "noun.feeling", "noun.food", "noun.group",
    "noun.location", "noun.motive", "noun.object", "noun.person", "noun.phenomenon",
    "noun.plant", "noun.possession", "noun.process", "noun.quantity", "noun.relation",
    "noun.shape", "noun.state", "noun.substance", "noun.time",
)  # fmt: skip
#: What a kitchen can meet; the data holds these files' synsets and their hypernyms.
KITCHEN_LEXFILES: Final = frozenset(
    {"noun.artifact", "noun.food", "noun.plant", "noun.substance", "noun.object"}
)


@dataclass(frozen=True, slots=True)
class Synset:
    """One synset: `masher.n.02`, its lexicographer file, and its hypernyms' ids.

    `hypernyms` is None for a synset outside the shipped part (a sense of a
    shipped lemma in another file, such as `wolf.n.04`, a person).
    """

    id: str  # the data.noun offset, "03724417"
    name: str
    lexname: str
    hypernyms: tuple[str, ...] | None

    @property
    def shipped(self) -> bool:
        return self.hypernyms is not None


def data_dir() -> Path:
    return Path(str(importlib_resources.files("ontology_client") / "data" / "wordnet"))


class WordNetIndex:
    """The prebuilt index, read on first use and shared by every thread.

    The file is sorted lines (see wordnet_build); lookups bisect them, so
    loading is a decompression and a split (about 20 ms), not a parse.
    """

    def __init__(self, path: Path | None = None) -> None:
        self.path = path if path is not None else data_dir() / "index.tsv.gz"
        self._lock = threading.Lock()
        self._lemma_lines: list[bytes] | None = None
        self._synset_lines: list[bytes] = []

    def load(self) -> None:
        with self._lock:
            if self._lemma_lines is not None:
                return
            try:
                lines = gzip.decompress(self.path.read_bytes()).split(b"\n")
            except FileNotFoundError as err:
                raise KnowledgeGraphError(f"{self.path}: WordNet index not found") from err
            except (OSError, EOFError) as err:
                raise KnowledgeGraphError(f"{self.path}: unreadable WordNet index: {err}") from err
            expected = f"format {INDEX_FORMAT};".encode()
            if not lines or expected not in lines[0] or b"" not in lines[1:]:
                raise KnowledgeGraphError(f"{self.path}: not a format {INDEX_FORMAT} index")
            gap = lines.index(b"", 1)
            self._synset_lines = [line for line in lines[gap + 1 :] if line]
            self._lemma_lines = lines[1:gap]

    def senses(self, lemmas: Iterable[str]) -> dict[str, tuple[Synset, ...]]:
        """The synsets each known lemma denotes, in WordNet's order; unknown lemmas left out."""
        self.load()
        assert self._lemma_lines is not None
        out: dict[str, tuple[Synset, ...]] = {}
        for lemma in dict.fromkeys(lemmas):
            line = _find(self._lemma_lines, lemma)
            if line is not None:
                out[lemma] = tuple(self.synset(o) for o in line[1].split())
        return out

    def synset(self, offset: str) -> Synset:
        self.load()
        line = _find(self._synset_lines, offset)
        if line is None:
            raise KeyError(f"no synset {offset} in {self.path}")
        _, name, lexfile, hypernyms = line
        return Synset(
            offset,
            name,
            LEXNAMES[int(lexfile)],
            None if hypernyms == "-" else tuple(hypernyms.split()),
        )

    def ancestry(self, offsets: Iterable[str]) -> dict[str, Synset]:
        """These synsets and every hypernym above them, by id."""
        out: dict[str, Synset] = {}
        todo = list(offsets)
        while todo:
            offset = todo.pop()
            if offset in out:
                continue
            synset = out[offset] = self.synset(offset)
            todo.extend(synset.hypernyms or ())
        return out

    @property
    def lemma_count(self) -> int:
        self.load()
        assert self._lemma_lines is not None
        return len(self._lemma_lines)


def _find(lines: list[bytes], key: str) -> list[str] | None:
    """The tab-split line whose first field is `key`, by bisection."""
    probe = key.encode("utf-8") + b"\t"
    at = bisect.bisect_left(lines, probe)
    if at < len(lines) and lines[at].startswith(probe):
        return lines[at].decode("utf-8").split("\t")
    return None


@cache
def shared_index() -> WordNetIndex:
    """The process's one index (the file is read once, however many classifiers)."""
    return WordNetIndex()


@cache
def noun_exceptions() -> Mapping[str, tuple[str, ...]]:
    """WordNet's irregular plurals of shipped lemmas: `knives` -> (`knife`,)."""
    text = (data_dir() / "noun-exceptions.tsv").read_text(encoding="utf-8")
    out: dict[str, tuple[str, ...]] = {}
    for line in text.splitlines():
        plural, _, bases = line.partition("\t")
        out[plural] = tuple(bases.split())
    return out


def rdf_path() -> Path:
    """The shipped RDF (N-Triples, gzip) to load into a SPARQL server for `--ontology URL`."""
    return data_dir() / "wordnet-kitchen.nt.gz"
