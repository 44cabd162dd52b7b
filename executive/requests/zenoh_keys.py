"""The Zenoh key space of a kitchen executive, in one place so that the run,
the client and the docs cannot drift apart. Plain data: no Zenoh import.

    kitchen/<robot>/abort     queryable: abort and clean up
    kitchen/<robot>/drop      queryable: stop where it is, no cleanup
    kitchen/<robot>/pause     queryable: stop where it is and wait (resume goes on)
    kitchen/<robot>/resume    queryable: go on after a pause
    kitchen/<robot>/status    queryable: the same status object as the socket's
    kitchen/<robot>/events    publication: the status, each time it changes
    kitchen/<robot>/tree      publication: the tree's node statuses (at most 5 per second)
    kitchen/<robot>/alive     liveliness token, held while the run is alive

A request's payload is an optional JSON object (`{"token": "..."}`); every
reply is a JSON object with `ok`. `kitchen/*/status` asks every robot at once.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

KEY_SPACE = "kitchen"
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"  # Zenoh's (and rmw_zenoh's) router port, on loopback
COMMANDS = ("abort", "drop", "pause", "resume", "status")
DEFAULT_ROBOT = "robot"
_ROBOT_NAME = re.compile(r"[a-z0-9][a-z0-9_-]{0,62}")


@dataclass(frozen=True)
class ZenohOptions:
    """What `run --zenoh [CONFIG]` asks for. `config` is a Zenoh JSON5 file
    (endpoints, user/password authentication); without one the session
    stays on loopback at `endpoint`."""

    endpoint: str = DEFAULT_ENDPOINT
    config: Path | None = None
    ros2_names: bool = False
    ros2_domain: int = 0


def robot_key(name: str) -> str:
    """A robot's name as a key chunk: lower case (`Abe` is `abe`), letters,
    digits, `_` and `-`; raise ValueError naming what is wrong."""
    key = name.strip().lower()
    if not _ROBOT_NAME.fullmatch(key):
        shown = name if len(name) <= 80 else name[:80] + "..."
        raise ValueError(f"a robot name is 1 to 63 letters, digits, '_' or '-', "
                         f"starting with a letter or digit; found {shown!r}")
    return key


@dataclass(frozen=True)
class RobotKeys:
    robot: str  # already a key chunk (robot_key)

    def command(self, cmd: str) -> str:
        return f"{KEY_SPACE}/{self.robot}/{cmd}"

    @property
    def events(self) -> str:
        return f"{KEY_SPACE}/{self.robot}/events"

    @property
    def tree(self) -> str:
        return f"{KEY_SPACE}/{self.robot}/tree"

    @property
    def alive(self) -> str:
        return f"{KEY_SPACE}/{self.robot}/alive"


def robot_of(key: str) -> str | None:
    """The robot chunk of a key in the space (`kitchen/abe/alive` -> `abe`)."""
    parts = key.split("/")
    return parts[1] if len(parts) >= 3 and parts[0] == KEY_SPACE else None


ALL_ALIVE = f"{KEY_SPACE}/*/alive"


def all_command(cmd: str) -> str:
    return f"{KEY_SPACE}/*/{cmd}"
