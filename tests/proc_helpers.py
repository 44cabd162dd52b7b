"""A CLI subprocess for tests: `python -m executive ...` whose output is read
by a thread, so waiting for a line never blocks on pipe buffering."""

from __future__ import annotations

import os
import queue
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PY = sys.executable


class Proc:
    """A CLI subprocess whose output lines are read by a thread, so waiting for
    a line never blocks on pipe buffering and nothing it prints is lost."""

    def __init__(self, args: list[str], env: dict[str, str] | None = None, **kwargs) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})}
        self.popen = subprocess.Popen([PY, "-m", "executive", *args], cwd=ROOT, env=env,
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                      text=True, **kwargs)
        self.lines: queue.Queue[str | None] = queue.Queue()
        self.seen: list[str] = []
        threading.Thread(target=self._pump, daemon=True).start()

    def _pump(self) -> None:
        assert self.popen.stdout is not None
        for line in self.popen.stdout:
            self.lines.put(line)
        self.lines.put(None)

    def wait_for(self, pattern: str, timeout: float = 60.0) -> re.Match:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.1)
            except queue.Empty:
                continue
            if line is None:
                break
            self.seen.append(line)
            match = re.search(pattern, line)
            if match:
                return match
        raise AssertionError(f"never saw {pattern!r}; output:\n{''.join(self.seen)}")

    def listening(self) -> tuple[str, int]:
        """The host and port a `run --listen` says it listens on."""
        match = self.wait_for(r"listening for abort commands on ([\d.]+):(\d+)")
        return match.group(1), int(match.group(2))

    def finish(self, timeout: float = 120.0) -> str:
        """Wait for the exit; all output, including what was already read."""
        self.popen.wait(timeout=timeout)
        while (line := self.lines.get(timeout=10)) is not None:
            self.seen.append(line)
        return "".join(self.seen)

    def send_signal(self, sig: int) -> None:
        self.popen.send_signal(sig)

    @property
    def returncode(self) -> int | None:
        return self.popen.returncode

    def kill(self) -> None:
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait()


def free_port(pairs: int = 1) -> int:
    """A loopback TCP port that is free now, with the next `pairs - 1` free too
    (Groot2 takes PORT and PORT+1)."""
    import socket

    for _ in range(50):
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            port = probe.getsockname()[1]
        if port + pairs > 65535:
            continue
        try:
            for extra in range(1, pairs):
                with socket.socket() as other:
                    other.bind(("127.0.0.1", port + extra))
        except OSError:
            continue
        return port
    raise RuntimeError("no free loopback port")
