"""An endpoint that fails in every way a network can: each is abandoned within the
deadline, and the shipped WordNet answers instead, saying so.

Each fault is a small server thread on 127.0.0.1 (a socket, not a mock): one
that accepts and never answers, one that trickles a body or its headers
forever, a closed port, and ones that answer garbage. The elapsed times are
fault bounds (deadline 0.5 s, asserted under 3 s), not benchmarks.
"""

from __future__ import annotations

import contextlib
import json
import socket
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from ontology_client import Classifier
from ontology_client.cache import CACHE_ENV
from ontology_client.endpoint import SparqlEndpointSource

DEADLINE_S = 0.5
BOUND_S = 3.0  # deadline plus a generous margin for a loaded machine
ROOT = Path(__file__).resolve().parents[1]


class FaultServer:
    """A TCP server on a free 127.0.0.1 port that misbehaves as told, counting connections."""

    def __init__(self, behaviour: Callable[[FaultServer, socket.socket], None]) -> None:
        self.behaviour = behaviour
        self.connections = 0
        self.stopping = threading.Event()
        self._listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._listener.bind(("127.0.0.1", 0))
        self._listener.listen(16)
        self._listener.settimeout(0.05)
        self.port = int(self._listener.getsockname()[1])
        self.url = f"http://127.0.0.1:{self.port}/query"
        self._threads: list[threading.Thread] = []
        self._conns: list[socket.socket] = []
        self._lock = threading.Lock()
        self._acceptor = threading.Thread(target=self._accept, daemon=True)

    def __enter__(self) -> FaultServer:
        self._acceptor.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stopping.set()
        self._acceptor.join(2)
        self._listener.close()
        with self._lock:
            conns = list(self._conns)
        for conn in conns:
            with contextlib.suppress(OSError):
                conn.shutdown(socket.SHUT_RDWR)
        for t in self._threads:
            t.join(2)

    def _accept(self) -> None:
        while not self.stopping.is_set():
            try:
                conn, _ = self._listener.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            with self._lock:
                self.connections += 1
                self._conns.append(conn)
            t = threading.Thread(target=self._serve, args=(conn,), daemon=True)
            self._threads.append(t)
            t.start()

    def _serve(self, conn: socket.socket) -> None:
        try:
            read_request(conn)
            self.behaviour(self, conn)
        except OSError:
            pass
        finally:
            conn.close()


def read_request(conn: socket.socket) -> bytes:
    """Read one HTTP request (headers and Content-Length body), so replies are not reset."""
    conn.settimeout(5)
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = conn.recv(65536)
        if not chunk:
            return data
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    length = 0
    for line in head.split(b"\r\n"):
        if line.lower().startswith(b"content-length:"):
            length = int(line.split(b":", 1)[1])
    while len(body) < length:
        chunk = conn.recv(65536)
        if not chunk:
            break
        body += chunk
    return head + b"\r\n\r\n" + body


def silent(server: FaultServer, conn: socket.socket) -> None:
    server.stopping.wait()  # accepts, reads the request, never answers


def trickle_body(server: FaultServer, conn: socket.socket) -> None:
    conn.sendall(b"HTTP/1.1 200 OK\r\nContent-Type: application/sparql-results+json\r\n\r\n")
    conn.sendall(b'{"head": {"vars": ["x"]}, "results": {"bindings": [')
    while not server.stopping.wait(0.05):
        conn.sendall(b" ")  # a byte at a time, forever: each read succeeds


def trickle_headers(server: FaultServer, conn: socket.socket) -> None:
    conn.sendall(b"HTTP/1.1 200 OK\r\nX-Slow: ")
    while not server.stopping.wait(0.05):
        conn.sendall(b"a")


def answer(
    status: str, content_type: str, body: bytes
) -> Callable[[FaultServer, socket.socket], None]:
    def reply(server: FaultServer, conn: socket.socket) -> None:
        conn.sendall(
            f"HTTP/1.1 {status}\r\nContent-Type: {content_type}\r\n"
            f"Content-Length: {len(body)}\r\nConnection: close\r\n\r\n".encode()
            + body
        )

    return reply


def results(bindings: object) -> bytes:
    return json.dumps({"head": {"vars": ["x"]}, "results": {"bindings": bindings}}).encode()


@pytest.fixture(autouse=True)
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))


@pytest.fixture(scope="module")
def embedded() -> Classifier:
    c = Classifier()
    c.load()
    return c


@pytest.fixture
def closed_port() -> Iterator[str]:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    yield f"http://127.0.0.1:{port}/query"  # nothing listens there now


def sparql_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == "sparql-call" and t.is_alive()]


def wait_for_no_sparql_threads(timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not sparql_threads():
            return True
        time.sleep(0.02)
    return not sparql_threads()


def classify_timed(c: Classifier, kind: str) -> tuple[object, float]:
    started = time.perf_counter()
    result = c.classify(kind)
    return result, time.perf_counter() - started


def assert_fell_back(c: Classifier, embedded: Classifier, url: str, words: str) -> None:
    """The local WordNet answered (source ontology), and evidence and notes say why."""
    for kind in ("Banana", "SugarBag", "kitchen_knife", "mixing_bowl"):
        result, here = c.classify(kind), embedded.classify(kind)
        assert (result.type, result.source, result.resource) == (
            here.type,
            "ontology",
            here.resource,
        )
        assert result.evidence.startswith(here.evidence + f"; endpoint {url} {words}")
        assert result.evidence.endswith("; the local WordNet answered")
    assert len(c.notes) == 1, c.notes
    assert c.notes[0].startswith(f"endpoint {url} {words}")
    assert c.notes[0].endswith("; used the local WordNet")
    assert c.endpoint_failure is not None


# ---------------------------------------------------------------- slow servers


@pytest.mark.parametrize(
    ("behaviour", "words"),
    [(silent, "timed out"), (trickle_body, "timed out"), (trickle_headers, "timed out")],
    ids=["never-answers", "trickles-body", "trickles-headers"],
)
def test_a_slow_endpoint_is_abandoned_within_the_deadline(
    embedded: Classifier, behaviour: Callable[[FaultServer, socket.socket], None], words: str
) -> None:
    with FaultServer(behaviour) as server:
        c = Classifier(server.url, deadline_s=DEADLINE_S)
        _, elapsed = classify_timed(c, "Banana")
        print(f"\n{behaviour.__name__}: abandoned after {elapsed * 1000:.0f} ms "
              f"(deadline {DEADLINE_S * 1000:.0f} ms): {c.notes[0]}")  # fmt: skip
        assert DEADLINE_S * 0.9 <= elapsed < BOUND_S
        assert_fell_back(c, embedded, server.url, words)
        # The breaker is open: no kind waits on the endpoint again.
        connections = server.connections
        _, again = classify_timed(c, "Whisk")
        assert again < 0.2
        assert server.connections == connections == 1
        if behaviour is trickle_body:  # the abandoned call's socket was shut down: it ended
            assert wait_for_no_sparql_threads(1.0)
    # Whatever the fault, no worker outlives the server.
    assert wait_for_no_sparql_threads(2.0 + DEADLINE_S)


def test_a_slow_endpoint_at_load_opens_the_breaker_once(embedded: Classifier) -> None:
    with FaultServer(trickle_body) as server:
        c = Classifier(server.url, deadline_s=DEADLINE_S)
        started = time.perf_counter()
        c.load(["Banana", "kitchen_knife"])  # the scene's kinds fail: a note, not an exception
        elapsed = time.perf_counter() - started
        print(f"\nload against a trickling endpoint: {elapsed * 1000:.0f} ms")
        assert elapsed < BOUND_S + 1.0  # the local index is read here too
        typed = c.classify_items({"banana": ("Banana", None), "knife": ("kitchen_knife", None)})
        assert {c.source for c in typed.values()} == {"ontology"}
        assert server.connections == 1
        assert_fell_back(c, embedded, server.url, "timed out")


# ---------------------------------------------------------------- refused


def test_a_closed_port_fails_at_once(embedded: Classifier, closed_port: str) -> None:
    c = Classifier(closed_port, deadline_s=DEADLINE_S)
    _, elapsed = classify_timed(c, "Banana")
    print(f"\nclosed port: {elapsed * 1000:.1f} ms: {c.notes[0]}")
    assert elapsed < BOUND_S
    assert_fell_back(c, embedded, closed_port, "unreachable (connection refused in ")


# ---------------------------------------------------------------- garbage


@pytest.mark.parametrize(
    ("behaviour", "words"),
    [
        (answer("200 OK", "text/html", b"<html>It works!</html>"), "sent a bad response (not JSON"),
        (answer("200 OK", "application/sparql-results+json", b"[1, 2, 3]"), "sent a bad response"),
        (answer("200 OK", "application/json", b'{"head": {}, "rows": []}'),
         "sent a bad response (JSON without results.bindings)"),
        (answer("200 OK", "application/sparql-results+json", results([{"x": "Banana"}])),
         "sent a bad response (results.bindings is not a list"),
        (answer("200 OK", "application/sparql-results+json", b"\xff\xfe garbage"),
         "sent a bad response (not UTF-8"),
        (answer("500 Internal Server Error", "text/plain", b"Virtuoso 37000 Error"),
         "answered HTTP 500"),
        (answer("404 Not Found", "text/plain", b"no such endpoint"), "answered HTTP 404"),
        (answer("503 Service Unavailable", "text/plain", b"busy"), "answered HTTP 503"),
        (answer("200 OK", "application/sparql-results+json", b""), "sent a bad response"),
    ],
    ids=["html", "json-array", "json-no-bindings", "bad-rows", "not-utf8", "http-500",
         "http-404", "http-503", "empty-body"],
)  # fmt: skip
def test_garbage_from_the_endpoint_is_a_failure_not_an_answer(
    embedded: Classifier, behaviour: Callable[[FaultServer, socket.socket], None], words: str
) -> None:
    with FaultServer(behaviour) as server:
        c = Classifier(server.url, deadline_s=DEADLINE_S)
        _, elapsed = classify_timed(c, "Banana")
        print(f"\n{c.notes[0]} ({elapsed * 1000:.1f} ms)")
        assert elapsed < BOUND_S
        assert_fell_back(c, embedded, server.url, words)
        assert server.connections == 1


def test_a_connection_closed_mid_answer_is_a_failure(embedded: Classifier) -> None:
    def hang_up(server: FaultServer, conn: socket.socket) -> None:
        conn.sendall(b'HTTP/1.1 200 OK\r\nContent-Length: 500\r\n\r\n{"head":')

    with FaultServer(hang_up) as server:
        c = Classifier(server.url, deadline_s=DEADLINE_S)
        result, elapsed = classify_timed(c, "Banana")
        assert elapsed < BOUND_S
        assert result.source == "ontology"
        assert c.notes and server.url in c.notes[0]


def test_a_redirected_endpoint_is_a_failure_that_names_the_new_url(embedded: Classifier) -> None:
    # urllib would follow it with a GET that has lost the query; say where to go instead.
    ok = answer("200 OK", "application/sparql-results+json", results([]))
    with FaultServer(ok) as target:

        def moved(server: FaultServer, conn: socket.socket) -> None:
            conn.sendall(f"HTTP/1.1 301 Moved Permanently\r\nLocation: {target.url}\r\n"
                         "Content-Length: 0\r\nConnection: close\r\n\r\n".encode())  # fmt: skip

        with FaultServer(moved) as server:
            c = Classifier(server.url, deadline_s=DEADLINE_S)
            assert c.classify("Banana").source == "ontology"
            assert f"redirected to {target.url}; name that URL instead" in c.notes[0]


def test_failures_are_never_cached(tmp_path: Path) -> None:
    with FaultServer(answer("500 Internal Server Error", "text/plain", b"down")) as server:
        c = Classifier(server.url, deadline_s=DEADLINE_S, cache_dir=tmp_path / "c")
        c.classify("Banana")
    assert not list((tmp_path / "c").glob("*.json"))


# ---------------------------------------------------------------- knows nothing


def test_kinds_the_endpoint_does_not_know_are_typed_by_the_local_wordnet(
    embedded: Classifier,
) -> None:
    empty = answer("200 OK", "application/sparql-results+json", results([]))
    with FaultServer(empty) as server:
        c = Classifier(server.url, deadline_s=DEADLINE_S)
        banana, zorblax = c.classify("Banana"), c.classify("Zorblax")
        assert (banana.type, banana.source) == ("perishable", "ontology")
        assert banana.evidence.endswith(
            f"(fresh food, spoils outside the fridge); sense 2 of 2; not banana.n.01 (noun.plant); "
            f"endpoint {server.url} "
            "had no match; the local WordNet answered"
        )
        assert (zorblax.type, zorblax.source) == ("unknown", "default")
        assert c.endpoint_failure is None  # it worked, it just knew nothing
        assert any("had no match for 1 kind(s) (Banana)" in n for n in c.notes)
        strict = Classifier(server.url, deadline_s=DEADLINE_S, fill_misses=False)
        assert (strict.classify("Banana").type, strict.classify("Banana").source) == (
            "unknown",
            "default",
        )


# ---------------------------------------------------------------- exit


def test_an_abandoned_call_never_blocks_interpreter_exit() -> None:
    with FaultServer(trickle_headers) as server:  # a worker that no shutdown can reach
        script = textwrap.dedent(f"""
            import time
            from ontology_client import Classifier
            c = Classifier({server.url!r}, deadline_s={DEADLINE_S})
            c.load()
            t = time.perf_counter()
            print(c.classify("Banana").source, round(time.perf_counter() - t, 3), flush=True)
        """)
        started = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True,
                              text=True, timeout=30)  # fmt: skip
        elapsed = time.perf_counter() - started
        print(f"\nsubprocess with a stuck call exited in {elapsed:.2f} s: {proc.stdout.strip()}")
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.split()[0] == "ontology"
        # start-up and the index take ~0.3 s; the deadline 0.5 s; a hang would hit the timeout
        assert elapsed < 10


def test_the_endpoint_source_raises_one_error_type(closed_port: str) -> None:
    from ontology_client.errors import EndpointError, OntologyUnavailable

    source = SparqlEndpointSource(closed_port, deadline_s=DEADLINE_S)
    with pytest.raises(EndpointError) as info:
        source.senses(["banana"])
    assert isinstance(info.value, OntologyUnavailable)
    assert info.value.kind == "unreachable"
    assert info.value.elapsed_s < BOUND_S
    assert source.stats.failures == 1
