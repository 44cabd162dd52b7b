"""A SPARQL 1.1 endpoint holding the shipped WordNet RDF, as a knowledge source.

It answers the classifier's two questions (which synsets do these lemmas
denote, what is above these synsets) with the SPARQL of queries.py, over
HTTP with SPARQLWrapper, and keeps three promises:

* **A hard deadline per call.** SPARQLWrapper has no timeout by default, and
  its socket timeout bounds each read only: a server that trickles bytes
  keeps a call alive for ever (FINDINGS.md). So every call runs in a daemon
  worker thread and the caller waits at most `deadline_s` for it. An
  abandoned call is cut off where possible (its socket shut down once the
  response has started) and otherwise left to die on its socket timeout; as
  a daemon thread it never blocks interpreter exit.
* **Batches.** Lemmas and synsets travel in `VALUES` blocks, up to
  `batch_size` per request: a whole scene costs one senses request and one
  ancestry request, whatever its size.
* **A disk cache** (see cache.py) keyed by endpoint and query text: the
  second run in a week sends nothing.

Every failure (refused, unreachable, timed out, HTTP error, a body that is
not SPARQL JSON results) is raised as `EndpointError`, with a short
`problem` such as "unreachable (connection refused in 1 ms)"; the classifier
then falls back to the shipped WordNet and says so. Answers are remembered
for the life of the source, each with where it came from (`endpoint` or
`cache`), which `provenance_for` reports per kind.
"""

from __future__ import annotations

import http.client
import json
import socket
import threading
import time
import urllib.error
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final
from urllib.parse import urlsplit

from ontology_client import queries
from ontology_client.cache import DEFAULT_TTL_S, Bindings, QueryCache, is_bindings
from ontology_client.errors import EndpointError
from ontology_client.queries import ancestry_query, senses_query
from ontology_client.vocabulary import DEFAULT_DEADLINE_S, Source
from ontology_client.wordnet import Synset

#: Lemmas or synsets per request; query texts stay well under 100 kB (sent by POST).
DEFAULT_BATCH_SIZE: Final = 600
#: A SELECT answer larger than this is not a kitchen classification.
MAX_RESPONSE_BYTES: Final = 16 * 1024 * 1024
USER_AGENT: Final = "kitchen-executive-ontology-client/0.3 (SPARQLWrapper)"

Origin = Source  # "endpoint" or "cache"


@dataclass
class EndpointStats:
    """What a source did, for tests, reports and measurements."""

    requests: int = 0  # HTTP requests started
    cache_hits: int = 0  # answers read from the disk cache instead
    failures: int = 0  # requests that failed (any reason)
    request_s: list[float] = field(default_factory=list)  # wall time of each successful request
    #: What each request asked, in order: "senses" or "ancestry".
    queries: list[str] = field(default_factory=list)


class _BadResponse(Exception):
    """The endpoint answered, but not with SPARQL JSON results."""


class SparqlEndpointSource:
    """A remote SPARQL endpoint; thread-safe, cheap to construct, nothing sent until asked.

    `url` is the endpoint's query URL (`http://host:port/query`,
    `https://example.org/sparql`). `deadline_s` bounds each HTTP call;
    `cache_dir` / `cache_ttl_s` configure the disk cache (`cache_ttl_s <= 0`
    turns it off).
    """

    provenance: Source = "endpoint"

    def __init__(
        self,
        url: str,
        *,
        deadline_s: float = DEFAULT_DEADLINE_S,
        cache_dir: Path | str | None = None,
        cache_ttl_s: float = DEFAULT_TTL_S,
        batch_size: int = DEFAULT_BATCH_SIZE,
    ) -> None:
        parts = urlsplit(url)
        if parts.scheme not in ("http", "https") or not parts.hostname:
            raise ValueError(f"SPARQL endpoint must be an http(s) URL with a host, got {url!r}")
        if not deadline_s > 0:
            raise ValueError(f"deadline_s must be positive, got {deadline_s!r}")
        if batch_size < 1:
            raise ValueError(f"batch_size must be at least 1, got {batch_size!r}")
        self.url = url
        self.description = url
        self.deadline_s = float(deadline_s)
        self.batch_size = int(batch_size)
        self.cache = QueryCache(cache_dir, cache_ttl_s)
        self.stats = EndpointStats()
        self._lock = threading.Lock()
        self._senses: dict[str, tuple[tuple[Synset, ...], Origin]] = {}
        self._synsets: dict[str, tuple[Synset, Origin]] = {}
        self._closure: set[str] = set()  # synsets whose whole ancestry is in _synsets

    # ------------------------------------------------------------ protocol

    def load(self) -> None:
        """Import SPARQLWrapper now; nothing is sent until a kind is asked."""
        import SPARQLWrapper  # noqa: F401

    def forget(self) -> None:
        """Drop the answers held in memory (the disk cache expires by itself)."""
        with self._lock:
            self._senses.clear()
            self._synsets.clear()

    @property
    def notes(self) -> list[str]:
        """Problems worth a line in the run report that did not stop anything."""
        return list(self.cache.problems)

    def senses(self, lemmas: Iterable[str]) -> dict[str, tuple[Synset, ...]]:
        """Each known lemma's synsets in WordNet's order, asked in batches."""
        wanted = [lemma for lemma in dict.fromkeys(lemmas) if lemma]
        with self._lock:
            missing = [lemma for lemma in wanted if lemma not in self._senses]
        for chunk in _chunks(missing, self.batch_size):
            rows, origin = self._select(senses_query(chunk), "senses")
            found: dict[str, list[tuple[int, Synset]]] = {}
            for row in rows:
                lemma, rank, synset = _text(row, "lemma"), _text(row, "rank"), _uri(row, "synset")
                name, lexname = _text(row, "name"), _text(row, "lexname")
                offset = queries.synset_id(synset or "")
                if None in (lemma, rank, name, lexname, offset) or not str(rank).isdigit():
                    continue
                shipped = _text(row, "shipped") in ("true", "1")
                entry = Synset(str(offset), str(name), str(lexname), () if shipped else None)
                found.setdefault(str(lemma), []).append((int(str(rank)), entry))
            with self._lock:
                for lemma in chunk:
                    ranked = tuple(s for _, s in sorted(found.get(lemma, ()), key=lambda r: r[0]))
                    self._senses.setdefault(lemma, (ranked, origin))
        with self._lock:
            answers = {lemma: self._senses[lemma][0] for lemma in wanted}
        return {lemma: found for lemma, found in answers.items() if found}

    def ancestry(self, ids: Iterable[str]) -> dict[str, Synset]:
        """These synsets and every hypernym above them (one property-path query a batch)."""
        wanted = list(dict.fromkeys(ids))
        with self._lock:
            missing = [i for i in wanted if i not in self._closure]
        for chunk in _chunks(missing, self.batch_size):
            rows, origin = self._select(ancestry_query(chunk), "ancestry")
            names: dict[str, tuple[str, str]] = {}
            hypernyms: dict[str, set[str]] = {}
            for row in rows:
                sid = queries.synset_id(_uri(row, "s") or "")
                name, lexname = _text(row, "name"), _text(row, "lexname")
                if sid is None or name is None or lexname is None:
                    continue
                names[sid] = (name, lexname)
                hyper = queries.synset_id(_uri(row, "h") or "")
                hypernyms.setdefault(sid, set())
                if hyper is not None:
                    hypernyms[sid].add(hyper)
            with self._lock:
                for sid, (name, lexname) in names.items():
                    synset = Synset(sid, name, lexname, tuple(sorted(hypernyms[sid])))
                    self._synsets.setdefault(sid, (synset, origin))
                for sid in chunk:
                    self._closure.add(sid)
        out: dict[str, Synset] = {}
        with self._lock:
            todo = [i for i in wanted if i in self._synsets]
            while todo:
                sid = todo.pop()
                if sid in out or sid not in self._synsets:
                    continue
                out[sid] = self._synsets[sid][0]
                todo.extend(out[sid].hypernyms or ())
        return out

    def provenance_for(self, lemmas: Iterable[str], ids: Iterable[str]) -> Source:
        """`endpoint` if any answer behind these lemmas and synsets came over HTTP, else
        `cache`."""
        origins: set[str] = set()
        with self._lock:
            origins |= {self._senses[x][1] for x in lemmas if x in self._senses}
            origins |= {self._synsets[i][1] for i in ids if i in self._synsets}
        return "cache" if origins == {"cache"} else "endpoint"

    # ------------------------------------------------------------ HTTP

    def _select(self, query: str, what: str) -> tuple[Bindings, Origin]:
        """The bindings of a SELECT, from the disk cache or the endpoint (then cached)."""
        cached = self.cache.get(self.url, query)
        if cached is not None:
            with self._lock:
                self.stats.cache_hits += 1
            return cached, "cache"
        with self._lock:
            self.stats.requests += 1
            self.stats.queries.append(what)
        started = time.perf_counter()
        try:
            bindings = _call_with_deadline(lambda call: self._fetch(query, call), self.deadline_s)
        except _Deadline:
            elapsed = time.perf_counter() - started
            self._failed()
            raise EndpointError(
                self.url,
                f"timed out (no complete answer within the {self.deadline_s:g} s deadline; "
                f"abandoned after {_ms(elapsed)})",
                "timeout",
                elapsed,
            ) from None
        except Exception as err:
            elapsed = time.perf_counter() - started
            self._failed()
            kind, problem = _describe(err, elapsed)
            raise EndpointError(self.url, problem, kind, elapsed) from err
        elapsed = time.perf_counter() - started
        with self._lock:
            self.stats.request_s.append(elapsed)
        self.cache.put(self.url, query, bindings)
        return bindings, "endpoint"

    def _failed(self) -> None:
        with self._lock:
            self.stats.failures += 1

    def _fetch(self, query: str, call: _Call) -> Bindings:
        """One HTTP request, in the worker thread."""
        from SPARQLWrapper import JSON, POST, SPARQLWrapper

        sparql = SPARQLWrapper(self.url, agent=USER_AGENT)
        sparql.setMethod(POST)  # batches do not fit in a URL
        sparql.setReturnFormat(JSON)
        sparql.setQuery(query)
        # setTimeout() truncates to whole seconds (0.5 would become 0: no
        # timeout at all), so set the attribute. It bounds each socket read,
        # which lets an abandoned call end on a server that went silent.
        sparql.timeout = self.deadline_s
        result = sparql.query()
        response = result.response
        call.attach(response)
        try:
            # urllib follows a 301/302/303 for a POST by sending a GET without
            # the query: whatever comes back is not this query's answer.
            final = response.geturl()
            if final and final != self.url:
                raise _BadResponse(f"redirected to {final}; name that URL instead")
            body = response.read(MAX_RESPONSE_BYTES + 1)
        finally:
            response.close()
        if len(body) > MAX_RESPONSE_BYTES:
            raise _BadResponse(f"more than {MAX_RESPONSE_BYTES // (1024 * 1024)} MiB")
        return parse_select(body)


def parse_select(body: bytes) -> Bindings:
    """The `results.bindings` of a SPARQL 1.1 JSON results document, checked for shape."""
    try:
        document: Any = json.loads(body.decode("utf-8"))
    except UnicodeDecodeError as err:
        raise _BadResponse(f"not UTF-8: {err.reason}") from err
    except ValueError as err:
        raise _BadResponse(f"not JSON: {_snippet(body)}" if body.strip() else "empty body") from err
    if not isinstance(document, dict):
        raise _BadResponse(f"JSON {type(document).__name__}, not a results object")
    results = document.get("results")
    if not isinstance(results, dict) or "bindings" not in results:
        raise _BadResponse("JSON without results.bindings")
    bindings = results["bindings"]
    if not is_bindings(bindings):
        raise _BadResponse("results.bindings is not a list of {var: {type, value}} rows")
    return bindings


# ---------------------------------------------------------------- deadline


class _Deadline(Exception):
    """The worker did not finish in time."""


class _Call:
    """One call in a worker thread: its result, and a way to cut its connection."""

    def __init__(self) -> None:
        self.done = threading.Event()
        self.value: Any = None
        self.error: BaseException | None = None
        self._lock = threading.Lock()
        self._response: Any = None
        self._abandoned = False

    def attach(self, response: Any) -> None:
        """The worker got a response (headers read): remember it, or cut it if too late."""
        with self._lock:
            if not self._abandoned:
                self._response = response
                return
        _shut(response)

    def abandon(self) -> None:
        """The caller gave up: shut the connection so the worker's read ends now."""
        with self._lock:
            self._abandoned = True
            response, self._response = self._response, None
        if response is not None:
            _shut(response)


def _call_with_deadline(work: Callable[[_Call], Any], deadline_s: float) -> Any:
    """Run `work` in a daemon thread; its result, its exception, or `_Deadline`.

    A daemon thread, not a ThreadPoolExecutor: the executor's threads are
    joined at interpreter exit, so one stuck call would hang the executive's
    exit; a daemon thread is simply dropped.
    """
    call = _Call()

    def run() -> None:
        try:
            call.value = work(call)
        except BaseException as err:  # handed to the caller, who decides
            call.error = err
        finally:
            call.done.set()

    worker = threading.Thread(target=run, name="sparql-call", daemon=True)
    worker.start()
    if not call.done.wait(deadline_s):
        call.abandon()
        raise _Deadline
    if call.error is not None:
        raise call.error
    return call.value


def _shut(response: Any) -> None:
    """Best effort: shut the socket under an http.client response down, waking its reader.

    Closing a socket another thread is blocked on does not wake it on Linux;
    `shutdown` does. The path to the socket is http.client's, not a public
    API, hence the guard: if it moves, the worker ends on its read timeout.
    """
    try:
        sock = response.fp.raw._sock
        sock.shutdown(socket.SHUT_RDWR)
    except Exception:
        pass


# ---------------------------------------------------------------- errors


def _describe(err: BaseException, elapsed_s: float) -> tuple[str, str]:
    """(kind, problem) for an exception from the worker, phrased for a note."""
    took = _ms(elapsed_s)
    if isinstance(err, _BadResponse):
        return "bad-response", f"sent a bad response ({err}) in {took}"
    code = _http_status(err)
    if code is not None:
        detail = _snippet(_error_body(err))
        return "http", f"answered HTTP {code}{f' ({detail})' if detail else ''} in {took}"
    reason: object = err.reason if isinstance(err, urllib.error.URLError) else err
    if isinstance(reason, ConnectionRefusedError):
        return "unreachable", f"unreachable (connection refused in {took})"
    if isinstance(reason, socket.gaierror):
        return "unreachable", f"unreachable (host not found: {reason.strerror} in {took})"
    if isinstance(reason, TimeoutError):
        return "timeout", f"timed out (a read waited longer than the socket timeout; {took})"
    if isinstance(reason, ConnectionError | http.client.HTTPException):
        what = type(reason).__name__
        return "unreachable", f"connection failed ({what}: {reason or 'closed'} in {took})"
    if isinstance(reason, OSError):
        return "unreachable", f"unreachable ({reason.strerror or reason} in {took})"
    return "error", f"failed ({type(err).__name__}: {_snippet(str(err))} in {took})"


def _http_status(err: BaseException) -> int | None:
    """The HTTP status behind urllib's HTTPError or SPARQLWrapper's wrappers of it."""
    if isinstance(err, urllib.error.HTTPError):
        return err.code
    from SPARQLWrapper import SPARQLExceptions as sx

    codes = {
        sx.QueryBadFormed: 400,
        sx.Unauthorized: 401,
        sx.EndPointNotFound: 404,
        sx.URITooLong: 414,
        sx.EndPointInternalError: 500,
    }
    for cls, code in codes.items():
        if isinstance(err, cls):
            return code
    return None


def _error_body(err: BaseException) -> str:
    if isinstance(err, urllib.error.HTTPError):
        return str(err.reason)
    # SPARQLWrapper puts "Response:\n<repr of the body bytes>" in the message; keep the body.
    text = str(err)
    body = text.split("Response:", 1)[1].strip() if "Response:" in text else ""
    if len(body) >= 3 and body[0] == "b" and body[1] in "'\"" and body[-1] == body[1]:
        body = body[2:-1]
    return body


def _snippet(text: str | bytes, limit: int = 60) -> str:
    """One line of at most `limit` characters, for notes."""
    if isinstance(text, bytes):
        text = text[: limit * 4].decode("utf-8", "replace")
    one_line = " ".join(text.replace("\\n", " ").split())
    return one_line if len(one_line) <= limit else one_line[: limit - 1] + "…"


def _ms(seconds: float) -> str:
    return f"{seconds * 1000:.0f} ms"


# ---------------------------------------------------------------- helpers


def _chunks(items: Sequence[str], size: int) -> Iterable[list[str]]:
    for start in range(0, len(items), size):
        yield list(items[start : start + size])


def _uri(row: dict[str, dict[str, str]], var: str) -> str | None:
    term = row.get(var)
    if term is None or term.get("type") != "uri":
        return None
    return term["value"]


def _text(row: dict[str, dict[str, str]], var: str) -> str | None:
    """A literal's lexical form (plain, typed or tagged), or None."""
    term = row.get(var)
    if term is None or term.get("type") not in ("literal", "typed-literal"):
        return None
    return term["value"]
