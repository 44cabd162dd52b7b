"""The endpoint client against a real SPARQL server: oxigraph on 127.0.0.1.

The server holds the shipped WordNet RDF, so every classification through
HTTP (SPARQLWrapper, no mocks) must equal the local index's, with source
`endpoint`; a second classifier sharing the disk cache must answer
with source `cache` and send nothing (the server is stopped first to prove it).
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from ontology_client import Classification, Classifier
from ontology_client.cache import CACHE_ENV, QueryCache, default_cache_dir
from ontology_client.endpoint import SparqlEndpointSource
from ontology_client.wordnet import rdf_path

HERE = Path(__file__).resolve().parent
BENCHMARK_LISTS = sorted((HERE.parent / "benchmarks" / "data").glob("*.tsv"))
MINI_DUMP = HERE / "fixtures" / "ontology" / "mini_dump.json"

# The AbeSim kinds of the paper's two dumps, and more ways scenes name things.
SCENE_KINDS = [
    "PeeledRedOnion", "GratedMozzarellaBag", "SugarBag", "MediumBowl", "CookingKnife",
    "CiderVinegar", "MayonnaiseJar", "ButterBag", "FreshCilantro", "VanillaExtractBag",
    "AlmondExtractBag", "Masher", "CuttingBoard", "BakingSheet", "LargeBowl", "Colander",
    "CookingPot", "FryingPan", "Broccoli", "Potato", "Bacon", "Whisk", "BakingTray",
]  # fmt: skip
ODD_KINDS = [
    "frying_pan", "Frying_pan", "FRYING_PAN", "frying pan", "Orange", "orange", "Eggs",
    "Chef's_knife", "chef's knife", "Parmigiano-reggiano", "creme_fraiche", "Crème_fraîche",
    "Toaster", "Blender", "Kettle", "ChickenBreast", "SunflowerSeeds", "OnionPeel", "Zorblax",
    "KitchenTable", "Category:Meat", "Onion> } DROP", 'Quote"d',
]  # fmt: skip

# Kinds no AbeSim flag types: WordNet answers each.
WORDNET_KINDS = [
    "PeeledRedOnion", "GratedMozzarellaBag", "SugarBag", "CiderVinegar", "MayonnaiseJar",
    "FreshCilantro", "VanillaExtractBag", "Broccoli", "Potato", "Bacon", "saucepan_with_lid",
    "pepper_shaker", "tabasco", "scale", "candle", "dish_soap",
]  # fmt: skip


def oxigraph_binary() -> str:
    found = shutil.which("oxigraph", path=f"{Path(sys.executable).parent}{os.pathsep}"
                                            f"{os.environ.get('PATH', '')}")  # fmt: skip
    assert found, "the `oxigraph` server binary is missing: pip install oxigraph (a dev dependency)"
    return found


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Oxigraph:
    """`oxigraph serve-read-only` on a free 127.0.0.1 port, over a loaded store."""

    def __init__(self, store: Path) -> None:
        self.store = store
        self.proc: subprocess.Popen[bytes] | None = None
        self.url = ""

    def start(self) -> Oxigraph:
        for _attempt in range(3):  # the free port may be taken in between: try another
            port = free_port()
            self.url = f"http://127.0.0.1:{port}/query"
            self.proc = subprocess.Popen(
                [oxigraph_binary(), "serve-read-only", "--location", str(self.store),
                 "--bind", f"127.0.0.1:{port}"],
                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            )  # fmt: skip
            if self._wait_until_it_answers():
                return self
            self.stop()
        raise AssertionError("oxigraph did not start")

    def _wait_until_it_answers(self, timeout_s: float = 15.0) -> bool:
        assert self.proc is not None
        data = b"query=ASK%20%7B%7D"
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                return False
            try:
                req = urllib.request.Request(self.url, data=data, headers={
                    "Accept": "application/sparql-results+json",
                    "Content-Type": "application/x-www-form-urlencoded"})  # fmt: skip
                with urllib.request.urlopen(req, timeout=1) as resp:
                    if json.loads(resp.read()).get("boolean") is True:
                        return True
            except OSError:
                time.sleep(0.05)
        return False

    def stop(self) -> None:
        if self.proc is None:
            return
        self.proc.terminate()
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=5)
        if self.proc.stderr is not None:
            self.proc.stderr.close()
        self.proc = None


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shipped WordNet RDF, loaded into an oxigraph store once per module."""
    location = tmp_path_factory.mktemp("oxigraph") / "store"
    subprocess.run(
        [oxigraph_binary(), "load", "--location", str(location), "--file",
         str(rdf_path())],
        check=True, capture_output=True, timeout=60,
    )  # fmt: skip
    return location


@pytest.fixture(scope="module")
def server(store: Path) -> Iterator[Oxigraph]:
    ox = Oxigraph(store).start()
    try:
        yield ox
    finally:
        ox.stop()


@pytest.fixture(autouse=True)
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """No test reads or writes the user's real cache."""
    cache = tmp_path / "env-cache"
    monkeypatch.setenv(CACHE_ENV, str(cache))
    return cache


def all_kinds() -> list[str]:
    """The benchmark names, the scene-style names and the odd spellings."""
    listed = {
        line.split("\t")[0]
        for path in BENCHMARK_LISTS
        for line in path.read_text().splitlines()
        if line and not line.startswith("#")
    }
    dump = json.loads(MINI_DUMP.read_text())
    return sorted({*listed, *SCENE_KINDS, *ODD_KINDS, *(e["type"] for e in dump.values())})


def comparable(c: Classification) -> tuple[Any, ...]:
    return (c.type, c.evidence, c.resource, c.rule)


def remote_source(c: Classifier) -> SparqlEndpointSource:
    assert isinstance(c.source, SparqlEndpointSource)
    return c.source


@pytest.fixture(scope="module")
def embedded() -> Classifier:
    c = Classifier()
    c.load()
    return c


# ---------------------------------------------------------------- equivalence


def test_every_kind_is_typed_as_the_local_index_types_it(
    server: Oxigraph, embedded: Classifier, tmp_path: Path
) -> None:
    kinds = all_kinds()
    assert len(kinds) > 400
    remote = Classifier(server.url, cache_dir=tmp_path / "cache")
    remote.load()
    here, there = embedded.classify_many(kinds), remote.classify_many(kinds)
    differ = {k: (here[k], there[k]) for k in kinds if comparable(here[k]) != comparable(there[k])}
    assert differ == {}
    expected_source = {"ontology": "endpoint", "properties": "properties", "default": "default"}
    # An override that names a type is the product's own file: `ontology` either way.
    wrong_source = {
        k: (here[k].source, there[k].source)
        for k in kinds
        if there[k].source != expected_source[here[k].source]
        and not (here[k].evidence.startswith("override ") and here[k].resource is None)
    }
    assert wrong_source == {}
    assert sum(c.source == "endpoint" for c in there.values()) > 280
    assert remote.notes == []
    # ... and so are items (movable: appliances are not devices there).
    items = {f"item{i}": (k, None) for i, k in enumerate(kinds)}
    here_items, there_items = embedded.classify_items(items), remote.classify_items(items)
    assert {n: comparable(c) for n, c in there_items.items()} == {
        n: comparable(c) for n, c in here_items.items()
    }


def test_a_scene_costs_one_request_per_question(server: Oxigraph, tmp_path: Path) -> None:
    c = Classifier(server.url, cache_dir=tmp_path / "cache")
    items = {f"{kind.lower()}{i}": (kind, None) for i, kind in enumerate(SCENE_KINDS * 3)}
    started = time.perf_counter()
    typed = c.classify_items(items)
    elapsed = time.perf_counter() - started
    stats = remote_source(c).stats
    print(f"\n{len(items)} items: {stats.queries} in {elapsed * 1000:.0f} ms")
    # Every candidate lemma of every kind at once, then the hypernyms of all their senses.
    assert stats.queries == ["senses", "ancestry"]
    assert {c.source for c in typed.values()} <= {"endpoint", "properties"}
    c.classify_items(items)
    assert stats.requests == 2  # nothing asked twice


def test_load_with_the_scenes_kinds_classifies_them_in_one_batch(
    server: Oxigraph, tmp_path: Path
) -> None:
    c = Classifier(server.url, cache_dir=tmp_path / "cache")
    c.load(SCENE_KINDS)
    stats = remote_source(c).stats
    n = stats.requests
    assert n == 2
    for kind in SCENE_KINDS:
        c.classify(kind)
    assert stats.requests == n


# ---------------------------------------------------------------- disk cache


def test_a_second_classifier_answers_from_the_disk_cache_without_a_request(
    store: Path, tmp_path: Path
) -> None:
    cache_dir = tmp_path / "cache"
    ox = Oxigraph(store).start()
    try:
        first = Classifier(ox.url, cache_dir=cache_dir)
        started = time.perf_counter()
        fresh = first.classify_many(WORDNET_KINDS)
        print(f"\nendpoint: {(time.perf_counter() - started) * 1000:.1f} ms")
        assert {c.source for c in fresh.values()} == {"endpoint"}
    finally:
        ox.stop()  # from here on, any request would fail (and fall back, with a note)
    second = Classifier(ox.url, cache_dir=cache_dir)
    started = time.perf_counter()
    second.load()
    cached = second.classify_many(WORDNET_KINDS)
    print(f"cache: {(time.perf_counter() - started) * 1000:.1f} ms (load and classify)")
    stats = remote_source(second).stats
    assert stats.requests == 0
    assert stats.cache_hits > 0
    assert second.notes == []
    assert {c.source for c in cached.values()} == {"cache"}
    assert {k: comparable(c) for k, c in cached.items()} == {
        k: comparable(c) for k, c in fresh.items()
    }


def test_an_expired_cache_entry_is_asked_again(store: Path, tmp_path: Path) -> None:
    cache_dir = tmp_path / "cache"
    ox = Oxigraph(store).start()
    try:
        Classifier(ox.url, cache_dir=cache_dir).classify("Banana")
    finally:
        ox.stop()
    assert list(cache_dir.glob("*.json"))
    # Entries older than the TTL are misses: the stopped server is asked, fails,
    # and the local WordNet answers (the breaker then keeps it from trying again).
    late = Classifier(ox.url, cache_dir=cache_dir, cache_ttl_s=1e-9, deadline_s=1.0)
    result = late.classify("Banana")
    assert (result.type, result.source) == ("perishable", "ontology")
    assert remote_source(late).stats.requests == 1
    assert "unreachable" in late.notes[0]


def test_cache_entries_expire_and_are_checked(tmp_path: Path) -> None:
    cache = QueryCache(tmp_path, ttl_s=60)
    rows = [{"x": {"type": "uri", "value": "http://wordnet-rdf.princeton.edu/wn30/07722217-n"}}]
    cache.put("http://e/query", "SELECT 1", rows, now=1000.0)
    assert cache.get("http://e/query", "SELECT 1", now=1059.0) == rows
    assert cache.get("http://e/query", "SELECT 1", now=1061.0) is None  # expired
    assert cache.get("http://other/query", "SELECT 1", now=1001.0) is None  # keyed by endpoint
    assert cache.get("http://e/query", "SELECT 2", now=1001.0) is None  # and by query
    path = cache.path_for("http://e/query", "SELECT 1")
    path.write_text("{not json")
    assert cache.get("http://e/query", "SELECT 1", now=1001.0) is None  # corrupt: a miss
    entry = {"version": 1, "endpoint": "http://e/query", "query": "SELECT 1",
             "stored_at": 1000.0, "bindings": [{"x": "not a term"}]}  # fmt: skip
    path.write_text(json.dumps(entry))
    assert cache.get("http://e/query", "SELECT 1", now=1001.0) is None  # wrong shape: a miss
    assert QueryCache(tmp_path, ttl_s=0).get("http://e/query", "SELECT 1") is None  # off


def test_an_unwritable_cache_is_a_note_not_an_error(server: Oxigraph, tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache directory should be")
    c = Classifier(server.url, cache_dir=blocker / "sparql")
    assert c.classify("Banana").source == "endpoint"
    assert any("cannot write the SPARQL cache" in n for n in c.notes)


def test_the_cache_directory_comes_from_the_argument_env_or_home(
    server: Oxigraph, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, private_cache: Path
) -> None:
    Classifier(server.url).classify("Banana")  # no cache_dir: $KITCHEN_ONTOLOGY_CACHE
    assert list(private_cache.glob("*.json"))
    mine = tmp_path / "mine"
    Classifier(server.url, cache_dir=mine).classify("Banana")
    assert list(mine.glob("*.json"))
    monkeypatch.delenv(CACHE_ENV)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert default_cache_dir() == tmp_path / "home" / ".cache" / "kitchen-executive" / "sparql"


# ---------------------------------------------------------------- behaviour


def test_endpoint_answers_carry_evidence_and_resolution_rules(
    server: Oxigraph, tmp_path: Path
) -> None:
    c = Classifier(server.url, cache_dir=tmp_path / "cache")
    masher = c.classify("masher")
    assert (masher.type, masher.source, masher.resource, masher.rule) == (
        "utensil",
        "endpoint",
        "wn:masher.n.02",
        "snake_case",
    )
    assert masher.evidence == (
        "masher.n.02 > kitchen_utensil.n.01 (a tool, put away in a drawer); "
        "sense 2 of 2; not wolf.n.04 (noun.person)"
    )
    assert c.classify("TableSpoon").rule == "CamelCase; joined"
    assert c.classify("Strawberries").rule == "as given; singular"
    assert c.classify("toaster").type == "device"
    toaster = c.classify_items({"t": ("toaster", None)})["t"]
    assert (toaster.type, toaster.source) == ("utensil", "endpoint")
    assert c.classify("CookingKnife", {"canCut": True}).source == "properties"
    assert (c.classify("Zorblax").type, c.classify("Zorblax").source) == ("unknown", "default")


def test_concurrent_endpoint_classification_is_consistent(
    server: Oxigraph, embedded: Classifier, tmp_path: Path
) -> None:
    import threading

    c = Classifier(server.url, cache_dir=tmp_path / "cache")
    expected = {k: comparable(embedded.classify(k)) for k in WORDNET_KINDS}
    errors: list[BaseException] = []
    barrier = threading.Barrier(6)

    def work(offset: int) -> None:
        try:
            barrier.wait()
            kinds = WORDNET_KINDS[offset:] + WORDNET_KINDS[:offset]
            for kind in kinds:
                assert comparable(c.classify(kind)) == expected[kind]
        except BaseException as err:  # pragma: no cover - reported below
            errors.append(err)

    threads = [threading.Thread(target=work, args=(i * 3,)) for i in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert errors == []
    assert c.notes == []
