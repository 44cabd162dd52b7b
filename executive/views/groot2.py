"""Groot2's live view of the running tree, in the protocol BehaviorTree.CPP's
Groot2Publisher speaks: a ZeroMQ REP socket (default port 1667) answering
multipart requests whose first frame is a 6-byte header (protocol 2, a type
letter, a request id), and a PUB socket on the next port.

    'T' full tree  -> [reply header, BT.CPP 4 XML with _uid attributes]
    'S' statuses   -> [reply header, 3 bytes per node: uint16 uid, uint8 status]
    'B' blackboard -> [reply header, an empty MessagePack map]

A reply header is the request's 6 bytes and a 16-byte tree id; the id changes
whenever the tree does (the cleanup inserted), so Groot2 fetches it again.
Breakpoints and hooks are not supported: those requests get an error reply.
The tick thread prepares the bytes; the server thread only sends them.
"""

from __future__ import annotations

import contextlib
import struct
import threading
import uuid
from typing import Any

import zmq

from executive.errors import InputError
from executive.views.bt_model import IDLE, BtModel

DEFAULT_PORT = 1667
PROTOCOL = 2
HEADER = struct.Struct("<BBI")  # protocol, request type, request id
EMPTY_MSGPACK_MAP = b"\x80"
POLL_MS = 100
IDLE_FROM = 10  # BT.CPP sends 10 + the last status for a node that went idle


def status_buffer(statuses: list[tuple[int, int]], previous: dict[int, int]) -> bytes:
    """BT.CPP's status buffer; `previous` keeps each node's last non-idle status."""
    out = bytearray()
    for uid, code in statuses:
        if code == IDLE and uid in previous:
            shown = IDLE_FROM + previous[uid]
        else:
            shown = code
            if code != IDLE:
                previous[uid] = code
        out += struct.pack("<HB", uid, shown)
    return bytes(out)


class Groot2View:
    """A RunView: `tick` refreshes the tree's bytes, a thread answers Groot2."""

    def __init__(self, port: int = DEFAULT_PORT, host: str = "127.0.0.1") -> None:
        self.host, self.port = host, port
        self.model = BtModel()
        self._lock = threading.Lock()
        self._xml = b""
        self._tree_id = uuid.uuid4().bytes
        self._statuses = b""
        self._previous: dict[int, int] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._context: zmq.Context | None = None
        self._rep: zmq.Socket | None = None
        self._pub: zmq.Socket | None = None
        self.requests_served = 0

    def start(self, root: Any, ctx: Any) -> None:
        self._refresh(root)
        self._context = zmq.Context()
        try:
            self._rep = self._bind(zmq.REP, self.port)
            self._pub = self._bind(zmq.PUB, self.port + 1)
        except zmq.ZMQError as err:
            self._close()
            raise InputError([f"command line:1: --groot2 {self.port}: cannot listen on "
                              f"{self.host}:{self.port} and {self.port + 1}: {err}"]) from err
        self._thread = threading.Thread(target=self._serve, name="groot2", daemon=True)
        self._thread.start()

    def _bind(self, kind: int, port: int) -> zmq.Socket:
        assert self._context is not None
        sock = self._context.socket(kind)
        sock.setsockopt(zmq.LINGER, 0)
        sock.setsockopt(zmq.SNDTIMEO, 1000)
        try:
            sock.bind(f"tcp://{self.host}:{port}")
        except zmq.ZMQError:
            sock.close()
            raise
        return sock

    def tick(self, root: Any, ctx: Any) -> None:
        self._refresh(root)

    def line(self, text: str) -> None:
        pass

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self._close()

    def _close(self) -> None:
        for sock in (self._rep, self._pub):
            if sock is not None:
                with contextlib.suppress(zmq.ZMQError):
                    sock.close(linger=0)
        self._rep = self._pub = None
        if self._context is not None:
            self._context.term()
            self._context = None

    def _refresh(self, root: Any) -> None:
        changed = self.model.refresh(root)
        xml = self.model.xml().encode() if changed else None
        statuses = status_buffer(self.model.statuses(), self._previous)
        with self._lock:
            if xml is not None:
                self._xml, self._tree_id = xml, uuid.uuid4().bytes
            self._statuses = statuses

    def _serve(self) -> None:
        assert self._rep is not None
        poller = zmq.Poller()
        poller.register(self._rep, zmq.POLLIN)
        while not self._stop.is_set():
            try:
                if not poller.poll(POLL_MS):
                    continue
                frames = self._rep.recv_multipart(zmq.NOBLOCK)
                self._rep.send_multipart(self.reply(frames))
            except zmq.ZMQError:
                if self._stop.is_set():
                    return
                continue  # a peer that went away mid-request: serve the next one

    def reply(self, frames: list[bytes]) -> list[bytes]:
        """The reply frames for one request; public so the protocol can be tested."""
        if not frames or len(frames[0]) != HEADER.size:
            return [b"error", b"wrong request size"]
        protocol, kind, _request_id = HEADER.unpack(frames[0])
        if protocol != PROTOCOL:
            return [b"error", f"protocol {protocol} (this publisher speaks {PROTOCOL})".encode()]
        self.requests_served += 1
        with self._lock:
            header = frames[0] + self._tree_id
            if kind == ord("T"):
                return [header, self._xml]
            if kind == ord("S"):
                return [header, self._statuses]
        if kind == ord("B"):
            return [header, EMPTY_MSGPACK_MAP]
        if kind == ord("D"):  # the hooks dump: there are none
            return [header, b"[]"]
        if kind in (ord("A"), ord("X")):  # remove or disable all hooks: nothing to do
            return [header]
        return [b"error", f"request {chr(kind)!r} is not supported".encode()]
