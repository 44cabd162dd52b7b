"""The tree's node statuses as JSON for a publication (the Zenoh `tree` key),
throttled: at most one message per PERIOD_S, and only when something changed."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from typing import Any

from executive.views.bt_model import STATUS_NAME, BtModel

PERIOD_S = 0.2


class TreeFeedView:
    """A RunView that hands `publish` a JSON document of the tree: each node's
    uid, parent, category, name and status (BT.CPP's names for both)."""

    def __init__(self, publish: Callable[[str], None], robot: str,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.publish = publish
        self.robot = robot
        self.clock = clock
        self.model = BtModel()
        self._last_sent = -PERIOD_S
        self._last_body: tuple[Any, ...] | None = None
        self.sent = 0

    def start(self, root: Any, ctx: Any) -> None:
        self.tick(root, ctx)

    def tick(self, root: Any, ctx: Any) -> None:
        now = self.clock()
        if now - self._last_sent < PERIOD_S:
            return
        self.model.refresh(root)
        statuses = self.model.statuses()
        key = (self.model.version, tuple(statuses))
        if key == self._last_body:
            return
        self._last_body, self._last_sent = key, now
        codes = dict(statuses)
        nodes = [{"uid": n.uid, "parent": n.parent, "category": n.category, "id": n.bt_id,
                  "name": n.name, "status": STATUS_NAME[codes[n.uid]]} for n in self.model.nodes]
        self.publish(json.dumps({"robot": self.robot, "tick": ctx.tick,
                                 "tree_version": self.model.version, "nodes": nodes}))
        self.sent += 1

    def line(self, text: str) -> None:
        pass

    def stop(self) -> None:
        pass
