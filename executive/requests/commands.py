"""One answer to a command, whichever channel carried it (TCP socket, Zenoh,
a ROS 2 service): the token check and the command table live here, so that a
channel cannot forget the check or answer in a shape of its own."""

from __future__ import annotations

import hmac
from collections.abc import Callable
from typing import Any, Protocol

from executive.inputs.validation import quote

StatusProvider = Callable[[], dict[str, Any]]
COMMANDS = ("abort", "drop", "pause", "resume", "status")
REQUESTS = ("abort", "drop", "pause", "resume")  # queued for the tree; status is answered here


class Inbox(Protocol):
    def put(self, request: Any) -> None: ...


def token_ok(expected: str | None, given: object) -> bool:
    """True when no token is set, or `given` is it (compared in constant time)."""
    if expected is None:
        return True
    return isinstance(given, str) and hmac.compare_digest(given.encode(), expected.encode())


def answer(cmd: object, given_token: object, *, expected_token: str | None,
           submit: Callable[[str], None], status: StatusProvider) -> dict[str, Any]:
    """The reply object for one command; `submit(kind)` queues an abort, a
    drop, a pause or a resume. A refused command changes nothing."""
    if not token_ok(expected_token, given_token):
        return {"ok": False, "error": "missing or wrong token"}
    if cmd in REQUESTS:
        submit(str(cmd))
        return {"ok": True, "cmd": cmd, "accepted": True}
    if cmd == "status":
        return {"ok": True, "cmd": "status", **status()}
    return {"ok": False, "error": f"unknown cmd {quote(cmd)} (expected {', '.join(COMMANDS)})"}
