"""What an interruption request is, as the tree sees it.

Sources (keyboard, socket, signals, a recipe's script) put `StopRequest`s on one
thread-safe queue; the tree drains it once per tick (behaviours.abort). The
kinds and sources are enums here and the same strings in the run report.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field
from typing import Protocol


class RequestKind(enum.StrEnum):
    ABORT = "abort"  # stop the task and clean up
    DROP = "drop"  # stop where the robot is: no cleanup
    PAUSE = "pause"  # stop where the robot is, keep everything, wait for a resume
    RESUME = "resume"  # go on from where the pause stopped


class RequestSource(enum.StrEnum):
    KEYBOARD = "keyboard"
    SOCKET = "socket"
    SIGNAL = "signal"
    SCRIPT = "script"
    PAUSE_TIMEOUT = "pause-timeout"  # a pause that lasted longer than --pause-timeout
    ZENOH = "zenoh"  # a Zenoh query (kitchen/<robot>/abort)
    ROS2 = "ros2"  # a ROS 2 Trigger service call over Zenoh


@dataclass(frozen=True)
class StopRequest:
    kind: RequestKind
    source: RequestSource
    wall_time: float = field(default_factory=time.perf_counter)


class RequestInbox(Protocol):
    """The queue as the tree sees it: put by sources, drained once per tick."""

    def put(self, request: StopRequest) -> None: ...

    def drain(self) -> list[StopRequest]: ...
