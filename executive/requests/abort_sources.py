"""Where abort requests come from: the keyboard, a TCP socket, Ctrl-C.

Every source only puts a StopRequest on one thread-safe queue; the tree
drains that queue once per tick. No source touches the tree or the
simulation, so a request can arrive at any moment without racing a tick.
Scripted triggers live in the tree itself (behaviours.abort).
"""

from __future__ import annotations

import contextlib
import json
import os
import queue
import select
import signal
import socket
import sys
import threading
import time
from types import FrameType
from typing import Any, TextIO

from behaviours.interruptions import RequestKind, RequestSource, StopRequest
from executive.inputs.validation import quote
from executive.requests.commands import StatusProvider, answer

MAX_LINE_BYTES = 4096
MAX_CONNECTIONS = 32
IDLE_TIMEOUT_S = 10.0  # a client that sends no complete line for this long is let go
TOKEN_ENV = "KITCHEN_EXECUTIVE_TOKEN"


class AbortQueue:
    """The single inbox for abort requests, plus a hard-stop flag (second Ctrl-C, `q`)."""

    def __init__(self) -> None:
        self._queue: queue.SimpleQueue[StopRequest] = queue.SimpleQueue()
        self.hard_stop = threading.Event()

    def put(self, request: StopRequest) -> None:
        self._queue.put(request)

    def drain(self) -> list[StopRequest]:
        requests = []
        while True:
            try:
                requests.append(self._queue.get_nowait())
            except queue.Empty:
                return requests


class KeyboardSource:
    """`a` aborts, `d` drops, `p` pauses, `r` resumes, `q` quits; only when stdin is a
    terminal.

    The terminal goes to cbreak mode (keys arrive without Enter, no echo) and
    is restored on stop, whatever happens to the run.
    """

    def __init__(self, inbox: AbortQueue, stream: TextIO | None = None) -> None:
        self.inbox = inbox
        self.stream = stream if stream is not None else sys.stdin
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._saved: Any = None
        self._fd: int | None = None

    @property
    def available(self) -> bool:
        try:
            return self.stream is not None and self.stream.isatty()
        except (ValueError, OSError):
            return False

    def start(self) -> bool:
        if not self.available:
            return False
        import termios
        import tty

        self._fd = self.stream.fileno()
        self._saved = termios.tcgetattr(self._fd)
        tty.setcbreak(self._fd)
        self._thread = threading.Thread(target=self._read, name="keyboard-abort", daemon=True)
        self._thread.start()
        return True

    def _read(self) -> None:
        assert self._fd is not None
        while not self._stop.is_set():
            ready, _, _ = select.select([self._fd], [], [], 0.05)
            if not ready:
                continue
            try:
                data = os.read(self._fd, 64)
            except OSError:
                return
            if not data:
                return  # EOF: the terminal went away
            for key in data.decode("utf-8", "replace").lower():
                if key == "a":
                    self.inbox.put(StopRequest(RequestKind.ABORT, RequestSource.KEYBOARD))
                elif key == "d":
                    self.inbox.put(StopRequest(RequestKind.DROP, RequestSource.KEYBOARD))
                elif key == "p":
                    self.inbox.put(StopRequest(RequestKind.PAUSE, RequestSource.KEYBOARD))
                elif key == "r":
                    self.inbox.put(StopRequest(RequestKind.RESUME, RequestSource.KEYBOARD))
                elif key == "q":
                    self.inbox.hard_stop.set()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        if self._saved is not None and self._fd is not None:
            import termios

            with contextlib.suppress(termios.error, OSError):
                termios.tcsetattr(self._fd, termios.TCSADRAIN, self._saved)
            self._saved = None


class SignalSource:
    """The first Ctrl-C asks for an abort with cleanup; the second stops at once.
    SIGTERM (a supervisor shutting the executive down) stops at once too, so
    that the run still ends with its report rather than mid-motion."""

    def __init__(self, inbox: AbortQueue) -> None:
        self.inbox = inbox
        self._count = 0
        self._previous: dict[int, Any] = {}
        self.terminated = False

    def start(self) -> bool:
        if threading.current_thread() is not threading.main_thread():
            return False
        self._previous[signal.SIGINT] = signal.signal(signal.SIGINT, self._interrupt)
        self._previous[signal.SIGTERM] = signal.signal(signal.SIGTERM, self._terminate)
        return True

    def _interrupt(self, signum: int, frame: FrameType | None) -> None:
        self._count += 1
        if self._count == 1:
            self.inbox.put(StopRequest(RequestKind.ABORT, RequestSource.SIGNAL))
        else:
            self.inbox.hard_stop.set()

    def _terminate(self, signum: int, frame: FrameType | None) -> None:
        self.terminated = True
        self.inbox.hard_stop.set()

    def stop(self) -> None:
        for signum, previous in self._previous.items():
            signal.signal(signum, previous)
        self._previous = {}


class SocketSource:
    """JSON lines on TCP: {"cmd": "abort"|"drop"|"status"}; one JSON reply per line.

    A bad line gets {"ok": false, "error": ...} and never disturbs the run.
    Each connection is served by a short-lived thread; at most
    MAX_CONNECTIONS at once, lines longer than 4 KiB are refused.
    """

    def __init__(self, inbox: AbortQueue, host: str, port: int, status: StatusProvider,
                 token: str | None = None, max_connections: int = MAX_CONNECTIONS,
                 idle_timeout_s: float = IDLE_TIMEOUT_S) -> None:
        self.inbox = inbox
        self.status = status
        self.token = token or None
        self.idle_timeout_s = idle_timeout_s
        self._server = socket.create_server((host, port), reuse_port=False)
        self._server.settimeout(0.1)
        self.address: tuple[str, int] = self._server.getsockname()[:2]
        self._stop = threading.Event()
        self._slots = threading.BoundedSemaphore(max_connections)
        self._thread = threading.Thread(target=self._accept, name="socket-abort", daemon=True)

    def start(self) -> bool:
        self._thread.start()
        return True

    def _accept(self) -> None:
        while not self._stop.is_set():
            try:
                conn, _ = self._server.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            if not self._slots.acquire(blocking=False):
                with contextlib.suppress(OSError):
                    conn.sendall(b'{"ok": false, "error": "too many connections"}\n')
                    conn.close()
                continue
            threading.Thread(target=self._serve, args=(conn,), daemon=True).start()

    def _serve(self, conn: socket.socket) -> None:
        try:
            conn.settimeout(0.2)
            buffer = b""
            last_line = time.monotonic()
            while not self._stop.is_set():
                try:
                    chunk = conn.recv(4096)
                except TimeoutError:
                    if time.monotonic() - last_line > self.idle_timeout_s:
                        self._reply(conn, {"ok": False, "error": "idle too long"})
                        return
                    continue
                if not chunk:
                    return
                if b"\n" in chunk:
                    last_line = time.monotonic()
                buffer += chunk
                while b"\n" in buffer:
                    line, buffer = buffer.split(b"\n", 1)
                    self._reply(conn, self.handle_line(line))
                if len(buffer) > MAX_LINE_BYTES:
                    self._reply(conn, {"ok": False, "error": "line longer than 4096 bytes"})
                    return
        except OSError:
            return
        finally:
            with contextlib.suppress(OSError):
                conn.close()
            self._slots.release()

    @staticmethod
    def _reply(conn: socket.socket, reply: dict[str, Any]) -> None:
        conn.sendall((json.dumps(reply) + "\n").encode())

    def handle_line(self, line: bytes) -> dict[str, Any]:
        """Answer one request line; public so the protocol can be tested directly."""
        if len(line) > MAX_LINE_BYTES:
            return {"ok": False, "error": "line longer than 4096 bytes"}
        try:
            message = json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, ValueError, RecursionError) as err:
            return {"ok": False, "error": f"not a JSON line: {str(err)[:200]}"}
        if not isinstance(message, dict) or not isinstance(message.get("cmd"), str):
            return {"ok": False, "error": 'expected an object like {"cmd": "abort"}'}
        return answer(message["cmd"], message.get("token"), expected_token=self.token,
                      submit=lambda kind: self.inbox.put(
                          StopRequest(RequestKind(kind), RequestSource.SOCKET)),
                      status=self.status)

    def stop(self) -> None:
        self._stop.set()
        with contextlib.suppress(OSError):
            self._server.close()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)


def parse_host_port(text: str, default_host: str = "127.0.0.1") -> tuple[str, int]:
    """`HOST:PORT`, `:PORT` or `PORT`; raise ValueError with a readable reason."""
    host, sep, port_text = text.rpartition(":")
    if not sep:
        host, port_text = "", text
    host = host.strip("[]") or default_host
    try:
        port = int(port_text)
    except ValueError as err:
        raise ValueError(f"{quote(text)}: the port must be a number") from err
    if not 0 <= port <= 65535:
        raise ValueError(f"{quote(text)}: the port must be between 0 and 65535")
    return host, port
