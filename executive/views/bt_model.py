"""The running py_trees tree as BehaviorTree.CPP sees a tree: node categories,
a 16-bit uid per node, BT.CPP 4 XML, status codes. Groot2, the .btlog file and
the Zenoh tree feed all read it, so they agree on every uid.

Uids are given in depth-first order the first time a node is seen and never
reused, so a node keeps its uid when the cleanup subtree is inserted beside it.
Only the tick thread may call `refresh`, `xml` and `statuses` (the tree changes
on that thread); what they return is plain data for other threads.
"""

from __future__ import annotations

import uuid
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import py_trees
from py_trees.common import Status

TREE_ID = "KitchenExecutive"
MAX_UID = 0xFFFF  # BT.CPP's uids are uint16

# BT.CPP's NodeStatus values.
IDLE, RUNNING, SUCCESS, FAILURE = 0, 1, 2, 3
STATUS_CODE = {Status.INVALID: IDLE, Status.RUNNING: RUNNING, Status.SUCCESS: SUCCESS,
               Status.FAILURE: FAILURE}
STATUS_NAME = {IDLE: "IDLE", RUNNING: "RUNNING", SUCCESS: "SUCCESS", FAILURE: "FAILURE"}

# py_trees decorators with a BT.CPP built-in counterpart.
_BUILTIN_DECORATORS = {"Inverter": "Inverter", "Retry": "RetryUntilSuccessful",
                       "Repeat": "Repeat", "Timeout": "Timeout"}
# Leaves that only check and never act are BT.CPP conditions.
_CONDITION_PREFIXES = ("Check", "Is", "Verify")


@dataclass(frozen=True)
class BtNode:
    uid: int
    parent: int | None  # the parent's uid
    category: str  # Sequence, Fallback, Parallel, Decorator, Action, Condition
    bt_id: str  # the XML element: a BT.CPP built-in or the py_trees class name
    name: str
    builtin: bool  # BT.CPP knows bt_id; others are declared in TreeNodesModel


def classify(node: py_trees.behaviour.Behaviour) -> tuple[str, str, bool]:
    """(category, BT.CPP ID, whether BT.CPP has it built in) of one node."""
    if isinstance(node, py_trees.composites.Sequence):
        return "Sequence", "Sequence" if node.memory else "ReactiveSequence", True
    if isinstance(node, py_trees.composites.Selector):
        return "Fallback", "Fallback" if node.memory else "ReactiveFallback", True
    if isinstance(node, py_trees.composites.Parallel):
        return "Parallel", "Parallel", True
    cls = type(node).__name__
    if isinstance(node, py_trees.decorators.Decorator):
        builtin = _BUILTIN_DECORATORS.get(cls)
        return "Decorator", builtin or cls, builtin is not None
    if cls.startswith(_CONDITION_PREFIXES):
        return "Condition", cls, False
    return "Action", cls, False


class BtModel:
    def __init__(self) -> None:
        self._uids: dict[uuid.UUID, int] = {}
        self._next = 1
        self.nodes: list[BtNode] = []
        self._behaviours: list[py_trees.behaviour.Behaviour] = []
        self._shape: tuple[tuple[int, int | None], ...] = ()
        self.version = 0  # bumped each time the tree's shape changes

    def _uid(self, node: py_trees.behaviour.Behaviour) -> int:
        uid = self._uids.get(node.id)
        if uid is None:
            uid = min(self._next, MAX_UID)  # a tree of 65,535 nodes is not a kitchen's
            self._uids[node.id] = uid
            self._next += 1
        return uid

    def refresh(self, root: py_trees.behaviour.Behaviour) -> bool:
        """Re-read the tree's shape; True when it changed since the last call."""
        order: list[tuple[py_trees.behaviour.Behaviour, int | None]] = []

        def walk(node: py_trees.behaviour.Behaviour, parent: int | None) -> None:
            uid = self._uid(node)
            order.append((node, parent))
            for child in node.children:
                walk(child, uid)

        walk(root, None)
        shape = tuple((self._uids[n.id], p) for n, p in order)
        if shape == self._shape:
            return False
        self._shape = shape
        self._behaviours = [n for n, _ in order]
        self.nodes = []
        for node, parent in order:
            category, bt_id, builtin = classify(node)
            self.nodes.append(BtNode(self._uids[node.id], parent, category, bt_id, node.name,
                                     builtin))
        self.version += 1
        return True

    def statuses(self) -> list[tuple[int, int]]:
        """(uid, BT.CPP status) of every node, in tree order."""
        return [(m.uid, STATUS_CODE[b.status]) for m, b in zip(self.nodes, self._behaviours,
                                                               strict=True)]

    def xml(self) -> str:
        """The tree as BT.CPP 4 XML with `_uid` attributes (what BT.CPP's
        WriteTreeToXML writes with metadata), custom nodes in TreeNodesModel."""
        root = ET.Element("root", BTCPP_format="4")
        tree = ET.SubElement(root, "BehaviorTree", ID=TREE_ID, _fullpath="")
        elements: dict[int, ET.Element] = {}
        for node in self.nodes:
            parent = tree if node.parent is None else elements[node.parent]
            elements[node.uid] = ET.SubElement(parent, node.bt_id, name=node.name,
                                               _uid=str(node.uid))
        models = ET.SubElement(root, "TreeNodesModel")
        declared: set[str] = set()
        for node in self.nodes:
            if not node.builtin and node.bt_id not in declared:
                declared.add(node.bt_id)
                ET.SubElement(models, node.category, ID=node.bt_id)
        ET.indent(root)
        return ET.tostring(root, encoding="unicode", xml_declaration=False) + "\n"
