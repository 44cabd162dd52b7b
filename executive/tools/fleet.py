"""`python -m executive abort|drop|status --zenoh`: commands to one robot or
the whole fleet on a Zenoh network, and `python -m executive router`, a Zenoh
router on loopback for a fleet to meet at (what rmw_zenoh's `rmw_zenohd` is
to ROS 2 nodes).

Every wait is bounded: one query with a timeout, one liveliness query with a
timeout. `status --all` lists the robots whose liveliness token is alive, so
a robot whose process died is gone from the list as soon as its link closes.
"""

from __future__ import annotations

import json
import signal
import threading
from dataclasses import dataclass
from typing import Any

import zenoh

from executive.errors import InputError
from executive.requests.zenoh_keys import (
    ALL_ALIVE,
    RobotKeys,
    ZenohOptions,
    all_command,
    robot_of,
)
from executive.requests.zenoh_link import reason, session_config

DEFAULT_TIMEOUT_S = 2.0


@dataclass
class FleetReply:
    robot: str | None
    reply: dict[str, Any]


def client_session(options: ZenohOptions) -> zenoh.Session:
    """A Zenoh client of whoever listens at the endpoint; raise OSError when nobody does."""
    try:
        return zenoh.open(session_config(options, mode="client", listen=[],
                                         connect=[options.endpoint]))
    except zenoh.ZError as err:
        raise OSError(f"no Zenoh network at {options.endpoint}: {reason(err)}") from err


def _decode(payload: zenoh.ZBytes) -> dict[str, Any]:
    try:
        value = json.loads(payload.to_bytes().decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return {"ok": False, "error": "a reply that is not JSON"}
    return value if isinstance(value, dict) else {"ok": False, "error": "a reply that is not "
                                                  "a JSON object"}


def request(session: zenoh.Session, robot: str | None, cmd: str, token: str | None = None,
            timeout: float = DEFAULT_TIMEOUT_S) -> list[FleetReply]:
    """Send `cmd` to one robot (or every robot, `robot=None`); the replies that
    came within `timeout`, errors included."""
    key = all_command(cmd) if robot is None else RobotKeys(robot).command(cmd)
    payload = json.dumps({"token": token}) if token else None
    replies: list[FleetReply] = []
    for reply in session.get(key, payload=payload, timeout=timeout):
        if reply.ok is not None:
            body = _decode(reply.ok.payload)
            replies.append(FleetReply(robot_of(str(reply.ok.key_expr)), body))
        else:
            body = _decode(reply.err.payload) if reply.err is not None else {}
            if body.get("error") == "Timeout" or not body:
                continue  # Zenoh's own timeout marker, not a robot's answer
            replies.append(FleetReply(body.get("robot"), body))
    return replies


def alive(session: zenoh.Session, timeout: float = DEFAULT_TIMEOUT_S) -> list[str]:
    """The robots whose liveliness token is alive, sorted."""
    robots = set()
    for reply in session.liveliness().get(ALL_ALIVE, timeout=timeout):
        if reply.ok is not None and (robot := robot_of(str(reply.ok.key_expr))):
            robots.add(robot)
    return sorted(robots)


def fleet_status(session: zenoh.Session, token: str | None = None,
                 timeout: float = DEFAULT_TIMEOUT_S) -> list[dict[str, Any]]:
    """One entry per live robot: its status reply, or why there is none."""
    answers = {r.robot: r.reply for r in request(session, None, "status", token, timeout)}
    return [answers.get(robot, {"ok": False, "robot": robot, "error": "alive, no status reply"})
            for robot in alive(session, timeout)]


def main_fleet(cmd: str, robot: str | None, everyone: bool, options: ZenohOptions,
               token: str | None, timeout: float = DEFAULT_TIMEOUT_S) -> int:
    """Print one JSON line per robot; 0 when every addressed robot said ok."""
    try:
        session = client_session(options)
    except OSError as err:
        print(f"{cmd}: {err}")
        return 1
    try:
        if cmd == "status" and everyone:
            rows = fleet_status(session, token, timeout)
        else:
            rows = [r.reply for r in request(session, None if everyone else robot, cmd, token,
                                             timeout)]
    finally:
        session.close()
    if not rows:
        who = "no robot answered" if everyone else f"robot {robot!r} did not answer"
        print(f"{cmd}: {who} on {options.endpoint} within {timeout:g} s")
        return 1
    for row in rows:
        print(json.dumps(row))
    return 0 if all(row.get("ok") for row in rows) else 1


def main_router(options: ZenohOptions) -> int:
    """A Zenoh router on the endpoint until Ctrl-C or SIGTERM."""
    try:
        session = zenoh.open(session_config(options, mode="router", listen=[options.endpoint],
                                            connect=[]))
    except zenoh.ZError as err:
        raise InputError([f"command line:1: router: cannot listen on {options.endpoint}: "
                          f"{reason(err)}"]) from err
    done = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: done.set())
    print(f"zenoh router on {options.endpoint} (multicast scouting off)", flush=True)
    try:
        while not done.wait(0.5):
            pass
    finally:
        session.close()
    return 0
