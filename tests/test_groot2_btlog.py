"""Groot2's view and the .btlog file, checked by a client and a reader written
here from BehaviorTree.CPP's published header (groot2_protocol.h, FileLogger2)
alone: 6-byte request header `<BBI` (protocol 2, type, id), reply header plus a
16-byte tree id, 3 bytes per node for statuses; .btlog = int32 N, XML,
int64 first timestamp, uint64 transitions (45 bits time, 16 uid, 3 status)."""

from __future__ import annotations

import random
import struct
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import py_trees
import zmq
from proc_helpers import Proc, free_port
from py_trees.common import Status

from executive.inputs.recipe import load_recipe
from executive.requests.abort_sources import AbortQueue
from executive.tree import build_tree
from executive.views.groot2 import Groot2View

BT_STATUS = {Status.INVALID: 0, Status.RUNNING: 1, Status.SUCCESS: 2, Status.FAILURE: 3}


class Groot2Client:
    """Speaks the protocol from the header; every wait bounded by RCVTIMEO."""

    def __init__(self, port: int) -> None:
        self.context = zmq.Context()
        self.sock = self._connect(port)
        self.port = port

    def _connect(self, port: int) -> zmq.Socket:
        sock = self.context.socket(zmq.REQ)
        sock.setsockopt(zmq.LINGER, 0)
        sock.setsockopt(zmq.RCVTIMEO, 2000)
        sock.setsockopt(zmq.SNDTIMEO, 2000)
        sock.connect(f"tcp://127.0.0.1:{port}")
        return sock

    def ask(self, kind: bytes, protocol: int = 2) -> list[bytes]:
        request_id = random.getrandbits(32)
        header = struct.pack("<BBI", protocol, kind[0], request_id)
        self.sock.send_multipart([header])
        try:
            frames = self.sock.recv_multipart()
        except zmq.Again:
            self.sock.close()  # a REQ socket that missed its reply cannot send again
            self.sock = self._connect(self.port)
            raise
        if frames[0] != b"error":
            assert frames[0][:6] == header and len(frames[0]) == 22
        return frames

    def tree(self) -> tuple[bytes, ET.Element]:
        frames = self.ask(b"T")
        return frames[0][6:], ET.fromstring(frames[1])

    def statuses(self) -> tuple[bytes, dict[int, int]]:
        frames = self.ask(b"S")
        body = frames[1]
        assert len(body) % 3 == 0
        return frames[0][6:], {struct.unpack_from("<H", body, i)[0]: body[i + 2]
                               for i in range(0, len(body), 3)}

    def close(self) -> None:
        self.sock.close()
        self.context.term()


def tree_nodes(root: ET.Element) -> list[ET.Element]:
    """The nodes of the tree, depth first (what BT.CPP writes under BehaviorTree)."""
    tree = root.find("BehaviorTree")
    assert tree is not None and root.get("BTCPP_format") == "4"
    return [e for e in tree.iter() if e is not tree]


def preorder(node: py_trees.behaviour.Behaviour) -> list[str]:
    return [node.name] + [name for child in node.children for name in preorder(child)]


def _small_tree() -> tuple[py_trees.composites.Sequence, py_trees.composites.Sequence]:
    class CheckDoorClosed(py_trees.behaviour.Behaviour):
        def update(self) -> Status:
            return Status.SUCCESS

    class Grasp(py_trees.behaviour.Behaviour):
        def update(self) -> Status:
            return Status.RUNNING

    cleanup = py_trees.composites.Sequence("execute cleanup", memory=True, children=[])
    root = py_trees.composites.Sequence("root", memory=False, children=[
        CheckDoorClosed("door closed"),
        py_trees.composites.Selector("task, or clean up", memory=False, children=[
            py_trees.decorators.Inverter("not", Grasp("grasp")), cleanup]),
    ])
    return root, cleanup


def test_groot2_tree_and_statuses_match_the_py_trees_tree_as_it_grows() -> None:
    root, cleanup = _small_tree()
    port = free_port(pairs=2)
    view = Groot2View(port)
    root.tick_once()
    view.start(root, None)
    client = Groot2Client(port)
    try:
        tree_id, xml = client.tree()
        nodes = tree_nodes(xml)
        assert [(n.tag, n.get("name")) for n in nodes] == [
            ("ReactiveSequence", "root"), ("CheckDoorClosed", "door closed"),
            ("ReactiveFallback", "task, or clean up"), ("Inverter", "not"),
            ("Grasp", "grasp"), ("Sequence", "execute cleanup")]
        models = {(m.tag, m.get("ID")) for m in xml.find("TreeNodesModel")}
        assert models == {("Condition", "CheckDoorClosed"), ("Action", "Grasp")}
        uids = {n.get("name"): int(n.get("_uid")) for n in nodes}
        by_name = {n.name: n for n in root.iterate()}
        same_id, statuses = client.statuses()
        assert same_id == tree_id and set(statuses) == set(uids.values())
        assert {name: statuses[uid] for name, uid in uids.items()} == {
            name: BT_STATUS[by_name[name].status] for name in uids}

        cleanup.add_children([py_trees.behaviours.Success("open fridge"),
                              py_trees.behaviours.Running("put onion in fridge")])
        root.tick_once()
        view.tick(root, None)
        new_id, grown = client.tree()
        assert new_id != tree_id
        grown_uids = {n.get("name"): int(n.get("_uid")) for n in tree_nodes(grown)}
        assert {k: grown_uids[k] for k in uids} == uids  # a node keeps its uid
        assert grown_uids["open fridge"] not in uids.values()
        _, statuses = client.statuses()
        by_name = {n.name: n for n in root.iterate()}
        assert {name: statuses[uid] for name, uid in grown_uids.items()} == {
            name: BT_STATUS[by_name[name].status] for name in grown_uids}
        assert client.ask(b"B")[1] == b"\x80"  # an empty MessagePack map
        assert client.ask(b"I")[0] == b"error"  # breakpoints are not supported
        assert client.ask(b"T", protocol=1)[0] == b"error"
    finally:
        client.close()
        view.stop()


def read_btlog(path: Path) -> tuple[ET.Element, int, list[tuple[int, int, int]]]:
    data = path.read_bytes()
    (size,) = struct.unpack_from("<i", data, 0)
    xml = ET.fromstring(data[4:4 + size])
    (first,) = struct.unpack_from("<q", data, 4 + size)
    rest = data[12 + size:]
    assert len(rest) % 8 == 0
    transitions = []
    for (value,) in struct.iter_unpack("<Q", rest):
        transitions.append((value & ((1 << 45) - 1), (value >> 45) & 0xFFFF, value >> 61))
    return xml, first, transitions


def test_a_run_shows_in_groot2_with_its_cleanup_and_leaves_a_btlog(tmp_path: Path) -> None:
    recipe = "recipes/paper_cut_onion.yaml"  # aborted by its script while carrying the knife
    port, btlog = free_port(pairs=2), tmp_path / "run.btlog"
    offline = build_tree(load_recipe(Path(recipe)), AbortQueue())
    started = time.time()
    proc = Proc(["run", recipe, "--quiet", "--speed", "4", "--groot2", str(port),
                 "--btlog", str(btlog)])
    seen: dict[bytes, ET.Element] = {}
    checked = 0
    try:
        proc.wait_for(r"groot2: publishing the tree")
        client = Groot2Client(port)
        for _ in range(600):  # at most ~60 s
            if proc.popen.poll() is not None:
                break
            try:
                tree_id, xml = client.tree()
                status_id, statuses = client.statuses()
            except zmq.Again:
                break  # the run ended between two requests
            seen.setdefault(tree_id, xml)
            if status_id == tree_id:
                assert set(statuses) == {int(n.get("_uid")) for n in tree_nodes(xml)}
                assert set(statuses.values()) <= {0, 1, 2, 3, 11, 12, 13}
                checked += 1
            time.sleep(0.1)
        client.close()
        proc.finish(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0 and checked > 5
    trees = list(seen.values())
    first_names = [n.get("name") for n in tree_nodes(trees[0])]
    assert first_names == preorder(offline)
    assert len(trees) >= 2, "the cleanup was never seen inserted"
    last = tree_nodes(trees[-1])
    cleanup = next(n for n in last if n.get("name") == "execute cleanup")
    assert len(cleanup) > 0  # the plan's actions, as children

    xml, first, transitions = read_btlog(btlog)
    assert abs(first / 1e6 - started) < 60
    uids = {int(n.get("_uid")): n for n in tree_nodes(xml)}
    assert transitions and all(uid in uids for _, uid, _ in transitions)
    assert all(status in (0, 1, 2, 3) for *_, status in transitions)
    times = [t for t, _, _ in transitions]
    assert times == sorted(times)
    root_uid = int(tree_nodes(xml)[0].get("_uid"))
    final = {uid: status for _, uid, status in transitions}
    assert final[root_uid] == 2  # the whole tree ended in success: aborted, cleaned, verified
    cleaned = next(n for n in tree_nodes(xml) if n.get("name") == "execute cleanup")
    assert len(cleaned) > 0 and final[int(cleaned.get("_uid"))] == 2


def test_a_groot2_port_in_use_is_bad_input_and_nothing_hangs() -> None:
    import socket
    import subprocess

    from proc_helpers import PY, ROOT

    port = free_port(pairs=2)
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", port + 1))
        taken.listen()
        result = subprocess.run([PY, "-m", "executive", "run", "recipes/onion_salad.yaml",
                                 "--quiet", "--groot2", str(port)], cwd=ROOT,
                                capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stdout + result.stderr
    assert f"--groot2 {port}: cannot listen" in result.stderr
    assert "Traceback" not in result.stderr
