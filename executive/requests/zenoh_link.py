"""The executive on a Zenoh network: queryables for abort, drop and status, a
publication of status changes and of the tree, and a liveliness token while
the run is alive (key layout: executive.requests.zenoh_keys).

Like the other sources it only puts requests on the abort queue. Each
queryable feeds a ring of QUERY_RING queries kept on Zenoh's side: under a
flood the oldest queries are dropped there (their senders time out) without
costing the tick loop anything, and one thread per command answers the rest.
A run refuses a robot name whose liveliness token is already alive, so that
`abort --robot abe` never reaches two robots.
"""

from __future__ import annotations

import contextlib
import json
import threading
import time
from pathlib import Path
from typing import Any

import zenoh
from zenoh.handlers import RingChannel

from behaviours.interruptions import RequestKind, RequestSource, StopRequest
from executive.errors import InputError
from executive.requests.abort_sources import MAX_LINE_BYTES, AbortQueue
from executive.requests.commands import StatusProvider, answer
from executive.requests.zenoh_keys import COMMANDS, RobotKeys, ZenohOptions

QUERY_RING = 32
NAME_CHECK_S = 1.0  # bound on each ask whether the robot's name is taken
NAME_CHECK_PAUSES_S = (0.0, 0.1, 0.15)
STATUS_POLL_S = 0.05  # how often the status is compared with the last one published
LOOPBACK_ANY_PORT = "tcp/127.0.0.1:0"


def reason(err: Exception) -> str:
    """Zenoh's message without the source location it appends, cut short."""
    return str(err).split(" at /", 1)[0].strip()[:200]


def load_config(config: Path | None) -> zenoh.Config:
    """The user's Zenoh JSON5 file, or an empty config; raise InputError with
    Zenoh's reason, cut short."""
    if config is None:
        return zenoh.Config()
    try:
        return zenoh.Config.from_file(str(config))
    except (zenoh.ZError, OSError) as err:
        raise InputError([f"{config}:1: not a Zenoh config: {reason(err)}"]) from err


def session_config(options: ZenohOptions, *, mode: str, listen: list[str],
                   connect: list[str]) -> zenoh.Config:
    """Multicast scouting is always off. Endpoints are the given loopback ones
    unless the config file sets its own (Zenoh's defaults listen on every
    interface, so they are never left in place)."""
    config = load_config(options.config)
    defaults = zenoh.Config()
    config.insert_json5("mode", json.dumps(mode))
    config.insert_json5("scouting/multicast/enabled", "false")
    for which, endpoints in (("listen", listen), ("connect", connect)):
        key = f"{which}/endpoints"
        if options.config is None or config.get_json(key) == defaults.get_json(key):
            config.insert_json5(key, json.dumps(endpoints))
    return config


def open_executive_session(options: ZenohOptions) -> zenoh.Session:
    """A peer that is the meeting point on the endpoint when nothing listens
    there yet, and otherwise joins whoever does (a router, another robot)."""
    try:
        return zenoh.open(session_config(options, mode="peer", listen=[options.endpoint],
                                         connect=[]))
    except zenoh.ZError as first:
        if "in use" not in str(first):
            raise InputError([f"command line:1: --zenoh: cannot open a session on "
                              f"{options.endpoint}: {reason(first)}"]) from first
    try:
        return zenoh.open(session_config(options, mode="peer", listen=[LOOPBACK_ANY_PORT],
                                         connect=[options.endpoint]))
    except zenoh.ZError as err:
        raise InputError([f"command line:1: --zenoh: cannot join {options.endpoint}: "
                          f"{reason(err)}"]) from err


class ZenohLink:
    """Started and stopped by the runner like the other abort sources."""

    def __init__(self, inbox: AbortQueue, status: StatusProvider, robot: str,
                 options: ZenohOptions, token: str | None = None) -> None:
        self.inbox = inbox
        self.status = status
        self.robot = robot
        self.keys = RobotKeys(robot)
        self.options = options
        self.token = token or None
        self.session: zenoh.Session | None = None
        self._threads: list[threading.Thread] = []
        self._declared: list[Any] = []
        self._stop = threading.Event()
        self._tree_pub: zenoh.Publisher | None = None
        self.ros2: Any = None

    # -- lifecycle ---------------------------------------------------------
    def start(self) -> bool:
        self.session = open_executive_session(self.options)
        try:
            self._declare()
        except BaseException:
            self.stop()  # the runner stops only sources that started
            raise
        return True

    def _declare(self) -> None:
        assert self.session is not None
        if self._name_taken():
            raise InputError([f"command line:1: --robot: a robot named {self.robot!r} is "
                              f"already on the Zenoh network at {self.options.endpoint}"])
        for cmd in COMMANDS:
            queryable = self.session.declare_queryable(self.keys.command(cmd),
                                                       RingChannel(QUERY_RING), complete=True)
            self._declared.append(queryable)
            self._spawn(f"zenoh-{cmd}", self._serve, queryable, cmd)
        events = self.session.declare_publisher(
            self.keys.events, congestion_control=zenoh.CongestionControl.DROP)
        self._tree_pub = self.session.declare_publisher(
            self.keys.tree, congestion_control=zenoh.CongestionControl.DROP)
        self._declared += [events, self._tree_pub]
        self._spawn("zenoh-events", self._publish_changes, events)
        if self.options.ros2_names:
            from executive.requests.ros2_service import Ros2Services

            self.ros2 = Ros2Services(self.session, self.robot, self.options.ros2_domain,
                                     self.command)
            self.ros2.start()
        self._declared.append(self.session.liveliness().declare_token(self.keys.alive))

    def _name_taken(self) -> bool:
        """Whether another run holds this robot's liveliness token. A session
        just opened may not know the network's tokens yet: ask a few times."""
        assert self.session is not None
        for pause in NAME_CHECK_PAUSES_S:
            time.sleep(pause)
            if any(r.ok is not None for r in self.session.liveliness().get(
                    self.keys.alive, timeout=NAME_CHECK_S)):
                return True
        return False

    def stop(self) -> None:
        self._stop.set()
        if self.ros2 is not None:
            self.ros2.stop()
        for declared in reversed(self._declared):
            with contextlib.suppress(Exception):
                declared.undeclare()
        for thread in self._threads:
            thread.join(timeout=1.0)
        if self.session is not None:
            with contextlib.suppress(Exception):
                self.session.close()
            self.session = None

    def _spawn(self, name: str, target: Any, *args: Any) -> None:
        thread = threading.Thread(target=target, args=args, name=name, daemon=True)
        thread.start()
        self._threads.append(thread)

    # -- requests ----------------------------------------------------------
    def command(self, cmd: str, payload: bytes | None,
                source: RequestSource = RequestSource.ZENOH) -> dict[str, Any]:
        """The reply object for one request whose payload is an optional JSON
        object carrying the token."""
        given: object = None
        if payload:
            if len(payload) > MAX_LINE_BYTES:
                return {"ok": False, "error": f"payload longer than {MAX_LINE_BYTES} bytes"}
            try:
                message = json.loads(payload.decode("utf-8"))
            except (UnicodeDecodeError, ValueError, RecursionError) as err:
                return {"ok": False, "error": f"not a JSON object: {reason(err)}"}
            if not isinstance(message, dict):
                return {"ok": False, "error": 'expected an object like {"token": "..."}'}
            given = message.get("token")
        reply = answer(cmd, given, expected_token=self.token,
                       submit=lambda kind: self.inbox.put(StopRequest(RequestKind(kind), source)),
                       status=self.status)
        return {**reply, "robot": self.robot}

    def _serve(self, queryable: zenoh.Queryable, cmd: str) -> None:
        key = self.keys.command(cmd)
        while not self._stop.is_set():
            try:
                query = queryable.handler.recv()
            except zenoh.ZError:
                return  # undeclared: the run is ending
            with query:  # the query is answered (final) when released
                payload = query.payload.to_bytes() if query.payload is not None else None
                try:
                    reply = self.command(cmd, payload)
                except Exception as err:  # a fault here must not end the service
                    reply = {"ok": False, "error": f"internal error: {str(err)[:200]}"}
                body = json.dumps(reply)
                with contextlib.suppress(zenoh.ZError):
                    if reply["ok"]:
                        query.reply(key, body, encoding=zenoh.Encoding.APPLICATION_JSON)
                    else:
                        query.reply_err(body, encoding=zenoh.Encoding.APPLICATION_JSON)

    # -- publications ------------------------------------------------------
    def _publish_changes(self, publisher: zenoh.Publisher) -> None:
        last: dict[str, Any] | None = None
        while not self._stop.wait(STATUS_POLL_S):
            with contextlib.suppress(Exception):
                status = self.status()
                shown = {k: v for k, v in status.items() if k != "tick"}
                if shown != last:
                    last = shown
                    publisher.put(json.dumps({**status, "robot": self.robot}),
                                  encoding=zenoh.Encoding.APPLICATION_JSON)

    def publish_tree(self, body: str) -> None:
        """Called from the tick thread; a put that would block is dropped."""
        if self._tree_pub is not None and not self._stop.is_set():
            with contextlib.suppress(zenoh.ZError):
                self._tree_pub.put(body, encoding=zenoh.Encoding.APPLICATION_JSON)
