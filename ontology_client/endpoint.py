"""A SPARQL 1.1 endpoint as a knowledge source: DBpedia's public one, or any other.

It answers the classifier's two questions (what does a name denote, which
resources answer a category query) with the same category query texts as
the embedded graph, over HTTP with SPARQLWrapper, and keeps three promises:

* **A hard deadline per call.** SPARQLWrapper has no timeout by default, and
  its socket timeout bounds each read only: a server that trickles bytes
  keeps a call alive for ever (FINDINGS.md). So every call runs in a daemon
  worker thread and the caller waits at most `deadline_s` for it. An
  abandoned call is cut off where possible (its socket shut down once the
  response has started) and otherwise left to die on its socket timeout; as
  a daemon thread it never blocks interpreter exit.
* **Batches.** Names and resources travel in `VALUES` blocks, up to
  `batch_size` per request: a whole scene costs one or two lookups of names
  plus one request per category query, whatever its size.
* **A disk cache** (see cache.py) keyed by endpoint and query text: the
  second run in a week sends nothing.

Every failure (refused, unreachable, timed out, HTTP error, a body that is
not SPARQL JSON results) is raised as `EndpointError`, with a short
`problem` such as "unreachable (connection refused in 1 ms)"; the classifier
then falls back to the embedded graph and says so. Answers are remembered
for the life of the source, each with where it came from (`endpoint` or
`cache`), which `provenance_for` reports per kind.

Name lookup follows the embedded graph's rules (sources.LocalGraphSource):
an exact resource name first, then a case-insensitive name, then an English
or untagged `rdfs:label`, then redirects. A remote graph cannot be searched
case-insensitively without a full scan, so the case-insensitive step tries
the common spellings only (as written, Sentence_case, lower case, Title_Case).
"""

from __future__ import annotations

import http.client
import json
import re
import socket
import threading
import time
import urllib.error
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final
from urllib.parse import urlsplit

from ontology_client.cache import DEFAULT_TTL_S, Bindings, QueryCache, is_bindings
from ontology_client.errors import EndpointError
from ontology_client.queries import (
    CategoryQuery,
    resolve_names_query,
    resolve_variants_query,
)
from ontology_client.sources import Lookup, _fold, lookup_via_redirects
from ontology_client.vocabulary import DBC, DBR, DEFAULT_DEADLINE_S, Source

#: Names or resources per request. The embedded vocabulary's ~550 concepts fit
#: one category query; query texts stay well under 100 kB (sent by POST).
DEFAULT_BATCH_SIZE: Final = 600
#: A SELECT answer larger than this is not a kitchen classification.
MAX_RESPONSE_BYTES: Final = 16 * 1024 * 1024
USER_AGENT: Final = "kitchen-executive-ontology-client/0.2 (SPARQLWrapper; +https://dbpedia.org)"

Origin = Source  # "endpoint" or "cache"


@dataclass
class EndpointStats:
    """What a source did, for tests, reports and measurements."""

    requests: int = 0  # HTTP requests started
    cache_hits: int = 0  # answers read from the disk cache instead
    failures: int = 0  # requests that failed (any reason)
    request_s: list[float] = field(default_factory=list)  # wall time of each successful request
    #: What each request asked, in order: "names", "variants", or a category query's name.
    queries: list[str] = field(default_factory=list)


class _BadResponse(Exception):
    """The endpoint answered, but not with SPARQL JSON results."""


class SparqlEndpointSource:
    """A remote SPARQL endpoint; thread-safe, cheap to construct, nothing sent until asked.

    `url` is the endpoint's query URL (`http://host:port/query`,
    `https://dbpedia.org/sparql`). `deadline_s` bounds each HTTP call;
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
        self._lookups: dict[str, tuple[Lookup | None, Origin]] = {}
        self._matches: dict[tuple[str, str], tuple[tuple[str, ...], Origin]] = {}
        self._query_names: set[str] = set()

    # ------------------------------------------------------------ protocol

    def load(self) -> None:
        """Import SPARQLWrapper now; nothing is sent (see `prefetch`)."""
        import SPARQLWrapper  # noqa: F401

    def prefetch(self, names: Iterable[str], queries: Sequence[CategoryQuery]) -> None:
        """Look these names up and run every category query over what they denote."""
        found = self.resolve(names)
        resources = list(dict.fromkeys(lk.resource for lk in found.values()))
        for query in queries:
            self.match(query, resources)

    def forget(self) -> None:
        """Drop the answers held in memory (the disk cache expires by itself)."""
        with self._lock:
            self._lookups.clear()
            self._matches.clear()

    @property
    def notes(self) -> list[str]:
        """Problems worth a line in the run report that did not stop anything."""
        return list(self.cache.problems)

    def resolve(self, names: Iterable[str]) -> dict[str, Lookup]:
        """Exact name, then case-insensitive name, then label; redirects followed."""
        wanted = [n for n in dict.fromkeys(names) if _askable(n)]
        with self._lock:
            missing = [n for n in wanted if n not in self._lookups]
        if missing:
            found = self._resolve_remote(missing)
            with self._lock:
                for name, entry in found.items():
                    self._lookups.setdefault(name, entry)
        with self._lock:
            entries = {n: self._lookups[n][0] for n in wanted}
        return {n: lk for n, lk in entries.items() if lk is not None}

    def match(self, query: CategoryQuery, resources: Sequence[str]) -> dict[str, tuple[str, ...]]:
        """Run one category query over the resources not answered before, in batches."""
        wanted = list(dict.fromkeys(resources))
        with self._lock:
            self._query_names.add(query.name)
            missing = [r for r in wanted if (query.name, r) not in self._matches]
        for chunk in _chunks(missing, self.batch_size):
            rows, origin = self._select(query.render(chunk), query.name)
            hits: dict[str, set[str]] = {}
            for row in rows:
                x, category = _uri(row, "x"), _uri(row, "category")
                if x and category and x.startswith(DBR) and category.startswith(DBC):
                    hits.setdefault(x[len(DBR) :], set()).add(category[len(DBC) :])
            with self._lock:
                for resource in chunk:
                    cats = tuple(sorted(hits.get(resource, ()), key=lambda c: (query.rank(c), c)))
                    self._matches.setdefault((query.name, resource), (cats, origin))
        with self._lock:
            answers = {r: self._matches[(query.name, r)][0] for r in wanted}
        return {r: cats for r, cats in answers.items() if cats}

    def provenance_for(self, names: Iterable[str], resources: Iterable[str]) -> Source:
        """`endpoint` if any answer behind these names and resources came over HTTP, else
        `cache`."""
        origins: set[str] = set()
        with self._lock:
            for name in names:
                if name in self._lookups:
                    origins.add(self._lookups[name][1])
            for resource in set(resources):
                for query_name in self._query_names:
                    entry = self._matches.get((query_name, resource))
                    if entry is not None:
                        origins.add(entry[1])
        return "cache" if origins == {"cache"} else "endpoint"

    # ------------------------------------------------------------ lookup

    def _resolve_remote(self, names: list[str]) -> dict[str, tuple[Lookup | None, Origin]]:
        """Two round trips at most: the names as written, then other spellings and labels.

        Most names a scene produces are either resource names as written or
        not known at all, so the second step is sent only for the misses.
        """
        redirects: dict[str, set[str]] = {}
        exists: set[str] = set()
        origin_of: dict[str, Origin] = {}
        for chunk in _chunks(names, self.batch_size):
            rows, origin = self._select(resolve_names_query(chunk), "names")
            origin_of.update(dict.fromkeys(chunk, origin))
            for row in rows:
                x = _local(row, "x")
                if x is not None:
                    exists.add(x)
                    _collect_redirects(row, x, redirects)
        out: dict[str, tuple[Lookup | None, Origin]] = {}
        for name in names:
            if name in exists:
                out[name] = (self._lookup(name, name, "resource", redirects), origin_of[name])
        misses = [n for n in names if n not in out]
        if not misses:
            return out
        # A chunk of misses: their spellings and labels (as variants) in one request.
        spelled: set[str] = set()
        by_fold: dict[str, list[tuple[str, str]]] = {}
        for chunk in _chunks(misses, max(1, self.batch_size // 4)):
            variants = {v for n in chunk for v in _case_variants(n) if v != n}
            labels = [v for n in chunk for v in _case_variants(n.replace("_", " "))]
            rows, origin = self._select(
                resolve_variants_query(sorted(variants), labels), "variants"
            )
            for name in chunk:
                origin_of[name] = _worst([origin_of[name], origin])
            for row in rows:
                x = _local(row, "x")
                if x is None:
                    continue
                if "label" in row:
                    label = _literal(row, "label")
                    if label is not None:
                        by_fold.setdefault(_fold(label), []).append((x, label))
                else:
                    spelled.add(x)
                _collect_redirects(row, x, redirects)
        for name in misses:
            spellings = sorted(v for v in _case_variants(name) if v in spelled)
            labelled = sorted(by_fold.get(_fold(name), ()))
            if spellings:  # a name beats a label, as in the embedded graph
                found = self._lookup(name, spellings[0], "case-insensitive name", redirects)
            elif labelled:
                resource, label = labelled[0]
                found = self._lookup(name, resource, f"label {label!r}", redirects)
            else:
                found = None
            out[name] = (found, origin_of[name])
        return out

    @staticmethod
    def _lookup(name: str, resource: str, via: str, redirects: dict[str, set[str]]) -> Lookup:
        # One target per redirect page (the smallest, should a graph hold two).
        return lookup_via_redirects(name, resource, via, {s: min(t) for s, t in redirects.items()})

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


def _askable(name: str) -> bool:
    """Names worth sending: not empty, not a category (lookups never yield categories)."""
    return bool(name) and not name.startswith("Category:")


def _case_variants(text: str) -> list[str]:
    """The spellings tried for a case-insensitive match, the text itself first.

    As written, Sentence case (Wikipedia's titles), and Title Case with words
    split at spaces, underscores and hyphens (`Parmigiano-Reggiano`).
    """
    sentence = text[:1].upper() + text[1:].lower()
    title = re.sub(r"(^|[ _-])(\w)", lambda m: m.group(1) + m.group(2).upper(), text.lower())
    return list(dict.fromkeys([text, sentence, title]))


def _chunks(items: Sequence[str], size: int) -> Iterable[list[str]]:
    for start in range(0, len(items), size):
        yield list(items[start : start + size])


def _uri(row: dict[str, dict[str, str]], var: str) -> str | None:
    term = row.get(var)
    if term is None or term.get("type") != "uri":
        return None
    return term["value"]


def _local(row: dict[str, dict[str, str]], var: str) -> str | None:
    """A resource's local name, or None for anything that is not a plain DBpedia resource."""
    iri = _uri(row, var)
    if iri is None or not iri.startswith(DBR) or iri.startswith(DBC):
        return None
    return iri[len(DBR) :]


def _literal(row: dict[str, dict[str, str]], var: str) -> str | None:
    term = row.get(var)
    if term is None or term.get("type") not in ("literal", "typed-literal"):
        return None
    lang = term.get("xml:lang")
    if lang not in (None, "", "en"):
        return None
    return term["value"]


def _collect_redirects(
    row: dict[str, dict[str, str]], start: str, out: dict[str, set[str]]
) -> None:
    """The hop-by-hop redirects of one answer row (?x -> ?t1 -> ?t2 ...)."""
    previous = start
    for hop in range(1, 10):
        var = f"t{hop}"
        if var not in row:
            break
        target = _local(row, var)
        if target is None:
            break
        out.setdefault(previous, set()).add(target)
        previous = target


def _worst(origins: Iterable[str]) -> Origin:
    """`endpoint` if any answer came over HTTP: that is what the decision relied on."""
    return "endpoint" if "endpoint" in set(origins) else "cache"
