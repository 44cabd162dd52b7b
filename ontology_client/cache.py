"""A disk cache of SPARQL answers, keyed by endpoint and query text, with an expiry.

A public endpoint is slow, rate-limited and sometimes down; the answers it
gives about onions and whisks change rarely. So each successful SELECT answer
is stored as one small JSON file named by a hash of the endpoint URL and the
exact query text, and reused until it is `ttl_s` old (7 days by default).
Only well-formed answers are stored: a failure is never cached, so the next
run asks again.

The directory is, in order: the `directory` argument, the environment
variable `KITCHEN_ONTOLOGY_CACHE`, `$XDG_CACHE_HOME/kitchen-executive/sparql`,
`~/.cache/kitchen-executive/sparql`. It is created on the first write.
Unreadable, corrupt, foreign or expired files are misses, never errors; a
directory that cannot be written is reported once (see `problems`) and the
client carries on without caching.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import threading
import time
from pathlib import Path
from typing import Any, Final

from ontology_client.vocabulary import DEFAULT_CACHE_TTL_S

#: The environment variable that overrides the default cache directory.
CACHE_ENV: Final = "KITCHEN_ONTOLOGY_CACHE"
#: How long an answer is reused: a week (a server's WordNet data changes with a rebuild only).
DEFAULT_TTL_S: Final = DEFAULT_CACHE_TTL_S
#: Bumped when the stored format changes, so old files become misses.
FORMAT_VERSION: Final = 1

Bindings = list[dict[str, dict[str, str]]]


def default_cache_dir() -> Path:
    """`$KITCHEN_ONTOLOGY_CACHE`, else the XDG cache home's `kitchen-executive/sparql`."""
    env = os.environ.get(CACHE_ENV, "").strip()
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME", "").strip()
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "kitchen-executive" / "sparql"


class QueryCache:
    """SELECT answers on disk, one JSON file per (endpoint, query); thread-safe.

    `ttl_s <= 0` turns the cache off (nothing is read or written).
    """

    def __init__(self, directory: Path | str | None = None, ttl_s: float = DEFAULT_TTL_S) -> None:
        self.directory = (
            Path(directory).expanduser() if directory is not None else default_cache_dir()
        )
        self.ttl_s = float(ttl_s)
        #: Problems met while writing (reported once each by the endpoint source).
        self.problems: list[str] = []
        self._lock = threading.Lock()

    @property
    def enabled(self) -> bool:
        return self.ttl_s > 0

    def path_for(self, endpoint: str, query: str) -> Path:
        """The file that holds (or would hold) this answer."""
        digest = hashlib.sha256(f"{endpoint}\n{query}".encode()).hexdigest()
        return self.directory / f"{digest}.json"

    def get(self, endpoint: str, query: str, now: float | None = None) -> Bindings | None:
        """The stored bindings, or None when absent, expired, corrupt or for another query."""
        if not self.enabled:
            return None
        path = self.path_for(endpoint, query)
        try:
            entry: Any = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(entry, dict) or entry.get("version") != FORMAT_VERSION:
            return None
        # The hash names the file; the stored texts prove it is this query's.
        if entry.get("endpoint") != endpoint or entry.get("query") != query:
            return None
        stored_at = entry.get("stored_at")
        if not isinstance(stored_at, int | float):
            return None
        age = (time.time() if now is None else now) - stored_at
        if age < 0 or age > self.ttl_s:
            return None
        bindings = entry.get("bindings")
        if not is_bindings(bindings):
            return None
        return bindings

    def put(self, endpoint: str, query: str, bindings: Bindings, now: float | None = None) -> None:
        """Store an answer atomically (write a temporary file, then rename it)."""
        if not self.enabled:
            return
        entry = {
            "version": FORMAT_VERSION,
            "endpoint": endpoint,
            "query": query,
            "stored_at": time.time() if now is None else now,
            "bindings": bindings,
        }
        path = self.path_for(endpoint, query)
        try:
            self.directory.mkdir(parents=True, exist_ok=True, mode=0o700)
            fd, tmp = tempfile.mkstemp(dir=self.directory, prefix=".tmp-", suffix=".json")
            try:
                with os.fdopen(fd, "w", encoding="utf-8") as out:
                    json.dump(entry, out, ensure_ascii=False)
                os.replace(tmp, path)
            except BaseException:
                Path(tmp).unlink(missing_ok=True)
                raise
        except OSError as err:
            message = f"cannot write the SPARQL cache in {self.directory}: {err.strerror or err}"
            with self._lock:
                if message not in self.problems:
                    self.problems.append(message)


def is_bindings(value: object) -> bool:
    """A SPARQL JSON `results.bindings` list: rows of {var: {"type": str, "value": str, ...}}.

    Shared with the endpoint's response parser: what is cached was checked alike.
    """
    if not isinstance(value, list):
        return False
    for row in value:
        if not isinstance(row, dict):
            return False
        for term in row.values():
            if not isinstance(term, dict):
                return False
            if not isinstance(term.get("type"), str) or not isinstance(term.get("value"), str):
                return False
    return True
