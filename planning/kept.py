"""Work kept per object while the same object comes back.

A large cleanup's batches share their kitchen's facts and walking costs (the
same frozenset, the same dict), and each batch asks for the same index of
them: building it again per batch cost 5-50 ms a batch at 400 items
(measured). What is kept is keyed by the object itself (`is`), not its value:
hashing a 16,000-entry dict to compare it would cost as much as the work. The
objects must not change while kept (a frozenset cannot; a problem's costs are
never changed after mapping).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

_T = TypeVar("_T")
_KEPT_MAX = 4  # per kind of work: the kitchens (or states) a run goes back and forth between

_KEPT: dict[Callable[..., Any], list[tuple[object, Any]]] = {}


def kept_for(obj: object, work: Callable[[Any], _T]) -> _T:
    """`work(obj)`, done once while `obj` (the same object) is asked about again."""
    kept = _KEPT.setdefault(work, [])
    for seen, result in kept:
        if seen is obj:
            return result
    result = work(obj)
    kept.insert(0, (obj, result))
    del kept[_KEPT_MAX:]
    return result
