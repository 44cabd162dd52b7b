"""The run as a `.btlog` file in BehaviorTree.CPP's FileLogger2 format, which
Groot2 replays:

    int32 N, N bytes of BT.CPP 4 XML (with _uid), int64 first timestamp (us since
    the epoch), then one little-endian uint64 per status change: bits 0-44 the
    microseconds since the first timestamp, bits 45-60 the node uid, 61-63 the status.

FileLogger2 writes the XML first because a BT.CPP tree never changes; ours
grows a cleanup subtree after an abort, so the file is written at the end of
the run with the final tree, and changes of nodes no longer in it (a cleanup
replaced by a replan) are left out.
"""

from __future__ import annotations

import struct
import time
from pathlib import Path
from typing import Any

from executive.views.bt_model import BtModel

MAX_TRANSITIONS = 2_000_000  # 16 MB: past that, later changes are not recorded
_TS_BITS, _UID_BITS = 45, 16


def pack_transition(usec: int, uid: int, status: int) -> bytes:
    value = (usec & ((1 << _TS_BITS) - 1)) | (uid << _TS_BITS) | (status << (_TS_BITS + _UID_BITS))
    return struct.pack("<Q", value)


def btlog_bytes(xml: str, first_usec: int, transitions: list[tuple[int, int, int]]) -> bytes:
    body = xml.encode()
    return b"".join([struct.pack("<i", len(body)), body, struct.pack("<q", first_usec),
                     *(pack_transition(*t) for t in transitions)])


class BtlogView:
    """A RunView that records every node's status changes, tick by tick."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.model = BtModel()
        self.first_usec = 0
        self.transitions: list[tuple[int, int, int]] = []
        self._last: dict[int, int] = {}

    def start(self, root: Any, ctx: Any) -> None:
        self.first_usec = time.time_ns() // 1000
        self._record(root)

    def tick(self, root: Any, ctx: Any) -> None:
        self._record(root)

    def line(self, text: str) -> None:
        pass

    def stop(self) -> None:
        if not self.model.nodes:
            return  # never started: nothing to replay
        present = {node.uid for node in self.model.nodes}
        kept = [t for t in self.transitions if t[1] in present]
        self.path.parent.mkdir(parents=True, exist_ok=True)
        partial = self.path.with_suffix(".btlog.part")
        partial.write_bytes(btlog_bytes(self.model.xml(), self.first_usec, kept))
        partial.replace(self.path)

    def _record(self, root: Any) -> None:
        self.model.refresh(root)
        usec = time.time_ns() // 1000 - self.first_usec
        for uid, code in self.model.statuses():
            if self._last.get(uid, 0) != code and len(self.transitions) < MAX_TRANSITIONS:
                self.transitions.append((usec, uid, code))
            self._last[uid] = code
