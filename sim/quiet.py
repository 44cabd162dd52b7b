"""pybullet's C core prints banners ("pybullet build time" on stderr,
"argv[0]=" on stdout) straight to the file descriptors, where they would mix
into the executive's output and the socket tests' line protocol. This
silences fds 1 and 2 for the few calls that print, without touching
Python's own sys.stdout/sys.stderr objects."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator


def _flush_c_stdio() -> None:
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None).fflush(None)


def _real_fds() -> list[int]:
    fds = []
    for stream in (sys.stdout, sys.stderr):
        try:
            fds.append(stream.fileno())
            stream.flush()
        except (AttributeError, OSError, ValueError):
            continue  # captured by pytest, or closed: nothing to silence
    return sorted(set(fds))


@contextlib.contextmanager
def quiet_native_output() -> Iterator[None]:
    fds = _real_fds()
    saved = [os.dup(fd) for fd in fds]
    try:
        with open(os.devnull, "w") as devnull:
            for fd in fds:
                os.dup2(devnull.fileno(), fd)
            yield
            _flush_c_stdio()  # C's printf buffers; flush while the fds still go nowhere
    finally:
        for fd, copy in zip(fds, saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)


with quiet_native_output():
    import pybullet  # noqa: F401  (imported here once, silently; others reuse it)
