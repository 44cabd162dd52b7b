"""What a run adds for the world outside its terminal, from its options: the
Zenoh link (a source of requests) and the views that publish the tree (the
Zenoh tree feed, Groot2, the .btlog file). Their libraries are imported only
when asked for, so a plain run never loads Zenoh or ZeroMQ."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from executive.requests.abort_sources import AbortQueue
from executive.requests.commands import StatusProvider
from executive.requests.zenoh_keys import DEFAULT_ROBOT, ZenohOptions, robot_key
from world.scene import Scene


def robot_name(given: str | None, scene: Scene) -> str:
    """The robot's key in the Zenoh space: `--robot`, else the scene's robot
    name where a scene gives one, else `robot`."""
    return robot_key(given or scene.robot.name or DEFAULT_ROBOT)


def remote_parts(zenoh: ZenohOptions | None, groot2: int | None, btlog: Path | None,
                 robot: str, inbox: AbortQueue, status: StatusProvider,
                 token: str | None) -> tuple[Any, list[Any]]:
    """(the Zenoh link or None, the extra views)."""
    link = None
    views: list[Any] = []
    if zenoh is not None:
        from executive.requests.zenoh_link import ZenohLink
        from executive.views.tree_feed import TreeFeedView

        link = ZenohLink(inbox, status, robot, zenoh, token=token)
        views.append(TreeFeedView(link.publish_tree, robot))
    if groot2 is not None:
        from executive.views.groot2 import Groot2View

        views.append(Groot2View(groot2))
    if btlog is not None:
        from executive.views.btlog import BtlogView

        views.append(BtlogView(btlog))
    return link, views
