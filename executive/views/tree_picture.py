"""The behaviour tree as a Graphviz picture coloured by status.

py_trees' own dot export draws the shape of the tree but not its statuses,
so every snapshot would look the same; here each node is filled by what it
is doing (running, succeeded, failed, not ticked) and carries its feedback.
"""

from __future__ import annotations

import py_trees
from py_trees.common import Status

FILL = {
    Status.RUNNING: "#9ecae1",
    Status.SUCCESS: "#a1d99b",
    Status.FAILURE: "#fc9272",
    Status.INVALID: "#f0f0f0",
}
MARK = {Status.RUNNING: "running", Status.SUCCESS: "success", Status.FAILURE: "failure",
        Status.INVALID: "-"}


def _shape(node: py_trees.behaviour.Behaviour) -> str:
    if isinstance(node, py_trees.composites.Selector):
        return "octagon"
    if isinstance(node, py_trees.composites.Sequence):
        return "box"
    if isinstance(node, py_trees.composites.Parallel):
        return "parallelogram"
    if isinstance(node, py_trees.decorators.Decorator):
        return "diamond"
    return "ellipse"


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def tree_to_dot(root: py_trees.behaviour.Behaviour, title: str = "") -> str:
    lines = ["digraph tree {", "  graph [rankdir=TB, fontname=Helvetica, labelloc=t, "
             f"label={_quote(title)}];",
             "  node [fontname=Helvetica, fontsize=10, style=filled];",
             "  edge [arrowhead=none];"]
    ids: dict[int, str] = {}
    for index, node in enumerate(root.iterate(direct_descendants=False)):
        ids[id(node)] = f"n{index}"
    for node in root.iterate():
        label = f"{node.name}\\n[{MARK[node.status]}]"
        if node.feedback_message:
            feedback = node.feedback_message
            label += "\\n" + (feedback if len(feedback) <= 40 else feedback[:37] + "...")
        quoted = '"' + label.replace('"', "'") + '"'
        lines.append(f"  {ids[id(node)]} [label={quoted}, shape={_shape(node)}, "
                     f"fillcolor={_quote(FILL[node.status])}];")
    for node in root.iterate():
        for child in node.children:
            lines.append(f"  {ids[id(node)]} -> {ids[id(child)]};")
    lines.append("}")
    return "\n".join(lines) + "\n"
