"""The executive on Zenoh, all on loopback, each executive in its own process
with its own simulation, talked to by Zenoh sessions of other processes (this
test's, and the CLI client's): abort, status, liveliness, the token, the ROS 2
naming with CDR from a second library, a fleet of robots met at a router."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
import zenoh
import zenoh.ext as zext
from conftest import assert_valid_report
from proc_helpers import PY, ROOT, Proc, free_port
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

# Long enough to be aborted from outside, in a kitchen that places no robots, so a
# run may take any robot name (the default AbeSim kitchen places Abe and Bea, and
# --robot picks one of them there).
RECIPE = "tests/fixtures/recipes/yaml_kitchen_salad.yaml"


def endpoint() -> str:
    return f"tcp/127.0.0.1:{free_port()}"


def start_run(at: str, robot: str | None, report: Path, *extra: str,
              env: dict[str, str] | None = None, speed: str = "1") -> Proc:
    args = ["run", RECIPE, "--quiet", "--speed", speed, "--zenoh", "--zenoh-endpoint", at,
            "--report", str(report), *extra]
    if robot is not None:
        args += ["--robot", robot]
    proc = Proc(args, env=env)
    proc.wait_for(r"zenoh: robot \S+ answers")
    proc.wait_for(r"step 1 begins")
    return proc


def client(*args: str, env: dict[str, str] | None = None) -> tuple[int, list[dict]]:
    """The CLI client in its own process; its exit code and JSON lines."""
    result = subprocess.run([PY, "-m", "executive", *args], cwd=ROOT, capture_output=True,
                            text=True, timeout=60, env={**os.environ, **(env or {})})
    rows = [json.loads(line) for line in result.stdout.splitlines() if line.startswith("{")]
    return result.returncode, rows


def session(at: str) -> zenoh.Session:
    config = zenoh.Config()
    config.insert_json5("mode", '"client"')
    config.insert_json5("connect/endpoints", json.dumps([at]))
    config.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(config)


def alive(s: zenoh.Session) -> set[str]:
    return {str(r.ok.key_expr) for r in s.liveliness().get("kitchen/*/alive", timeout=1.0)
            if r.ok is not None}


def finish(proc: Proc, report: Path) -> dict:
    proc.finish(timeout=120)
    data = json.loads(report.read_text())
    assert_valid_report(data)
    return data


def test_zenoh_abort_from_another_process_ends_verified_safe(tmp_path: Path) -> None:
    at, report = endpoint(), tmp_path / "report.json"
    proc = start_run(at, "Abe", report)
    watcher = session(at)
    try:
        events: list[dict] = []
        trees: list[dict] = []
        lively: list[tuple[str, str]] = []
        subs = [
            watcher.declare_subscriber("kitchen/abe/events",
                                       lambda s: events.append(json.loads(s.payload.to_bytes()))),
            watcher.declare_subscriber("kitchen/abe/tree",
                                       lambda s: trees.append(json.loads(s.payload.to_bytes()))),
            watcher.liveliness().declare_subscriber(
                "kitchen/*/alive", lambda s: lively.append((str(s.kind), str(s.key_expr)))),
        ]
        assert alive(watcher) == {"kitchen/abe/alive"}
        replies = list(watcher.get("kitchen/abe/status", timeout=2.0))
        status = json.loads(replies[0].ok.payload.to_bytes())
        assert status["ok"] and status["robot"] == "abe" and status["state"] == "running"
        code, rows = client("abort", "--zenoh", "--zenoh-endpoint", at, "--robot", "abe")
        assert code == 0 and rows == [{"ok": True, "cmd": "abort", "accepted": True,
                                       "robot": "abe"}]
        data = finish(proc, report)
        assert proc.returncode == 0
        assert data["outcome"] == "aborted" and data["safe"] is True
        assert data["abort"]["source"] == "zenoh"
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline and not any("DELETE" in k for k, _ in lively):
            time.sleep(0.05)
        assert any("DELETE" in kind and key == "kitchen/abe/alive" for kind, key in lively)
        assert any(e["abort"] is not None and e["abort"]["source"] == "zenoh" for e in events)
        assert trees and {"uid", "parent", "category", "name", "status"} <= set(
            trees[-1]["nodes"][0])
        assert any(n["name"] == "execute cleanup" and n["category"] == "Sequence"
                   for n in trees[-1]["nodes"])
        for sub in subs:
            sub.undeclare()
    finally:
        watcher.close()
        proc.kill()


def test_a_wrong_token_is_refused_and_the_run_goes_on(tmp_path: Path) -> None:
    at, report = endpoint(), tmp_path / "report.json"
    secret = {"KITCHEN_EXECUTIVE_TOKEN": "s3cret"}
    proc = start_run(at, "bea", report, env=secret)
    try:
        base = ["--zenoh", "--zenoh-endpoint", at, "--robot", "bea"]
        code, rows = client("abort", *base, "--token", "guess")
        assert code == 1 and rows[0]["ok"] is False
        assert rows[0]["error"] == "missing or wrong token"
        code, rows = client("drop", *base, env={"KITCHEN_EXECUTIVE_TOKEN": ""})
        assert code == 1 and rows[0]["error"] == "missing or wrong token"
        code, rows = client("status", *base, env=secret)
        assert code == 0 and rows[0]["state"] == "running" and rows[0]["abort"] is None
        code, rows = client("abort", *base, env=secret)
        assert code == 0 and rows[0]["accepted"] is True
        data = finish(proc, report)
        assert data["outcome"] == "aborted" and data["safe"] is True
    finally:
        proc.kill()


TRIGGER_KEY = ("0/kitchen_executive/{}/std_srvs::srv::dds_::Trigger_/"
               "RIHS01_eeff2cd6fa5ad9d27cdf4dec64818317839b62f212a91e6b5304b634b2062c5f")


def _typestore():
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg("uint8 structure_needs_at_least_one_member\n",
                                      "kitchen_test/msg/TriggerRequest"))
    store.register(get_types_from_msg("bool success\nstring message\n",
                                      "kitchen_test/msg/TriggerResponse"))
    return store


def _call_trigger(s: zenoh.Session, cmd: str, sequence: int) -> tuple[dict, dict, tuple]:
    store = _typestore()
    request = store.types["kitchen_test/msg/TriggerRequest"](
        structure_needs_at_least_one_member=0)
    payload = store.serialize_cdr(request, "kitchen_test/msg/TriggerRequest")
    gid = tuple(zext.UInt8(b) for b in range(100, 116))
    attachment = zext.z_serialize((zext.Int64(sequence), zext.Int64(time.time_ns()), gid))
    replies = list(s.get(TRIGGER_KEY.format(cmd), payload=bytes(payload), attachment=attachment,
                         timeout=2.0))
    assert len(replies) == 1 and replies[0].ok is not None
    sample = replies[0].ok
    response = store.deserialize_cdr(sample.payload.to_bytes(), "kitchen_test/msg/TriggerResponse")
    echoed = zext.z_deserialize(tuple[(zext.Int64, zext.Int64, tuple[(zext.UInt8,) * 16])],
                                sample.attachment)
    return {"success": response.success}, json.loads(response.message), echoed


def test_ros2_trigger_services_answer_cdr_from_another_library(tmp_path: Path) -> None:
    at, report = endpoint(), tmp_path / "report.json"
    proc = start_run(at, None, report, "--ros2-names")
    s = session(at)
    try:
        tokens = {str(r.ok.key_expr) for r in s.liveliness().get("@ros2_lv/0/**", timeout=1.0)
                  if r.ok is not None}
        nodes = [t for t in tokens if "/NN/" in t]
        servers = sorted(t for t in tokens if "/SS/" in t)
        assert len(nodes) == 1 and nodes[0].endswith("/NN/%/%/kitchen_executive")
        commands = ("abort", "drop", "pause", "resume", "status")
        assert len(servers) == len(commands)
        for token, cmd in zip(servers, commands, strict=True):
            parts = token.split("/")
            assert parts[0] == "@ros2_lv" and parts[1] == "0" and parts[5] == "SS"
            assert parts[8:12] == ["kitchen_executive", f"%kitchen_executive%{cmd}",
                                   "std_srvs::srv::dds_::Trigger_", TRIGGER_KEY.split("/")[-1]]
        result, status, echoed = _call_trigger(s, "status", sequence=7)
        assert result["success"] is True and status["state"] == "running"
        assert echoed[0] == 7 and echoed[2] == tuple(range(100, 116))
        result, reply, _ = _call_trigger(s, "abort", sequence=8)
        assert result["success"] is True and reply["accepted"] is True
        data = finish(proc, report)
        assert data["outcome"] == "aborted" and data["safe"] is True
        assert data["abort"]["source"] == "ros2"
    finally:
        s.close()
        proc.kill()


def test_ros2_trigger_is_refused_when_the_run_has_a_token(tmp_path: Path) -> None:
    at, report = endpoint(), tmp_path / "report.json"
    proc = start_run(at, None, report, "--ros2-names", "--token", "s3cret")
    s = session(at)
    try:
        result, reply, _ = _call_trigger(s, "abort", sequence=1)
        assert result["success"] is False and reply["error"] == "missing or wrong token"
        result, _status, _ = _call_trigger(s, "status", sequence=2)
        assert result["success"] is False
        code, rows = client("status", "--zenoh", "--zenoh-endpoint", at, "--robot", "robot",
                            "--token", "s3cret")
        assert code == 0 and rows[0]["abort"] is None and rows[0]["state"] == "running"
    finally:
        s.close()
        proc.kill()


@pytest.fixture
def router():
    at = endpoint()
    proc = Proc(["router", "--zenoh-endpoint", at])
    proc.wait_for("zenoh router on")
    yield at
    proc.send_signal(signal.SIGTERM)
    proc.finish(timeout=10)


def _fleet_status(at: str) -> dict[str, dict]:
    _code, rows = client("status", "--zenoh", "--zenoh-endpoint", at, "--all")
    return {row["robot"]: row for row in rows}


def test_a_fleet_abort_one_then_all_and_the_dead_disappear(router: str, tmp_path: Path) -> None:
    runs = {name: start_run(router, name, tmp_path / f"{name}.json")
            for name in ("abe", "bea", "cid")}
    try:
        fleet = _fleet_status(router)
        assert sorted(fleet) == ["abe", "bea", "cid"]
        assert all(row["state"] == "running" for row in fleet.values())

        runs["cid"].popen.kill()  # dies without a word
        killed = time.monotonic()
        watcher = session(router)
        gone = False
        while not gone and time.monotonic() - killed < 1.0:  # liveliness: within a second
            gone = "kitchen/cid/alive" not in alive(watcher)
            time.sleep(0.02)
        watcher.close()
        assert gone
        assert sorted(_fleet_status(router)) == ["abe", "bea"]

        code, rows = client("abort", "--zenoh", "--zenoh-endpoint", router, "--robot", "Abe")
        assert code == 0 and [r["robot"] for r in rows] == ["abe"]
        abe = finish(runs["abe"], tmp_path / "abe.json")
        assert abe["outcome"] == "aborted" and abe["safe"] is True
        assert _fleet_status(router)["bea"]["abort"] is None

        code, rows = client("abort", "--zenoh", "--zenoh-endpoint", router, "--all")
        assert code == 0 and [r["robot"] for r in rows] == ["bea"]
        bea = finish(runs["bea"], tmp_path / "bea.json")
        assert bea["outcome"] == "aborted" and bea["safe"] is True
        code, rows = client("status", "--zenoh", "--zenoh-endpoint", router, "--all")
        assert code == 1 and rows == []
    finally:
        for proc in runs.values():
            proc.kill()


def test_client_without_a_network_says_so_and_exits_1() -> None:
    result = subprocess.run([PY, "-m", "executive", "status", "--zenoh", "--zenoh-endpoint",
                             endpoint(), "--all"], cwd=ROOT, capture_output=True, text=True,
                            timeout=30)
    assert result.returncode == 1 and "no Zenoh network at tcp/127.0.0.1:" in result.stdout
    assert "Traceback" not in result.stdout + result.stderr
    result = subprocess.run([PY, "-m", "executive", "abort", "--zenoh"], cwd=ROOT,
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == 2 and "--robot NAME or --all" in result.stderr


def test_zenoh_user_password_from_the_config_file_keeps_others_out(tmp_path: Path) -> None:
    users = tmp_path / "users.txt"
    users.write_text("kitchen:s3cret\n")
    run_config, client_config = tmp_path / "run.json5", tmp_path / "client.json5"
    run_config.write_text(json.dumps({"transport": {"auth": {"usrpwd": {
        "user": "kitchen", "password": "s3cret", "dictionary_file": str(users)}}}}))
    client_config.write_text(json.dumps({"transport": {"auth": {"usrpwd": {
        "user": "kitchen", "password": "s3cret"}}}}))
    at, report = endpoint(), tmp_path / "report.json"
    proc = Proc(["run", RECIPE, "--quiet", "--speed", "1", "--zenoh", str(run_config),
                 "--zenoh-endpoint", at, "--robot", "abe", "--report", str(report)])
    try:
        proc.wait_for(r"step 1 begins")
        code, rows = client("status", "--zenoh", "--zenoh-endpoint", at, "--robot", "abe")
        assert code == 1 and rows == []  # no credentials: not even connected
        code, rows = client("abort", "--zenoh", str(client_config), "--zenoh-endpoint", at,
                            "--robot", "abe")
        assert code == 0 and rows[0]["accepted"] is True
        data = finish(proc, report)
        assert data["outcome"] == "aborted" and data["safe"] is True
    finally:
        proc.kill()


@pytest.mark.parametrize(("args", "message"), [
    (["run", RECIPE, "--zenoh", "/nonexistent/zenoh.json5"], "--zenoh: no config file"),
    (["run", RECIPE, "--zenoh", "--zenoh-endpoint", "127.0.0.1:7447"],
     "--zenoh-endpoint wants a Zenoh endpoint"),
    (["run", RECIPE, "--zenoh", "--robot", "a/b"], "--robot: a robot name is"),
    (["run", RECIPE, "--ros2-names"], "--ros2-names needs --zenoh"),
    (["run", RECIPE, "--btlog", "run.log"], "--btlog wants a file ending in .btlog"),
    (["run", RECIPE, "--groot2", "80"], "--groot2 wants a port"),
    (["status", "--all"], "--robot and --all need --zenoh"),
    (["abort", "--zenoh", "--robot", "abe", "--all"], "--robot NAME or --all"),
])
def test_bad_remote_options_exit_2_with_a_message(args: list[str], message: str) -> None:
    result = subprocess.run([PY, "-m", "executive", *args], cwd=ROOT, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert "Traceback" not in result.stderr


def test_a_broken_zenoh_config_file_is_bad_input(tmp_path: Path) -> None:
    broken = tmp_path / "zenoh.json5"
    broken.write_text("{ mode: ")
    result = subprocess.run([PY, "-m", "executive", "run", RECIPE, "--zenoh", str(broken)],
                            cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "not a Zenoh config" in result.stderr, result.stderr
    assert "Traceback" not in result.stderr


def test_a_second_robot_with_the_same_name_is_refused(router: str, tmp_path: Path) -> None:
    first = start_run(router, "abe", tmp_path / "first.json")
    try:
        result = subprocess.run([PY, "-m", "executive", "run", RECIPE, "--quiet", "--zenoh",
                                 "--zenoh-endpoint", router, "--robot", "Abe"], cwd=ROOT,
                                capture_output=True, text=True, timeout=120)
        assert result.returncode == 2, result.stdout + result.stderr
        assert "a robot named 'abe' is already on the Zenoh network" in result.stderr
        assert _fleet_status(router)["abe"]["state"] == "running"
    finally:
        first.kill()


def test_pause_and_resume_over_zenoh(tmp_path: Path) -> None:
    at, report = endpoint(), tmp_path / "report.json"
    proc = start_run(at, "abe", report, speed="5")
    try:
        base = ["--zenoh", "--zenoh-endpoint", at, "--robot", "abe"]
        code, rows = client("pause", *base)
        assert code == 0 and rows[0]["cmd"] == "pause" and rows[0]["accepted"] is True
        deadline = time.monotonic() + 10
        paused = False
        while not paused and time.monotonic() < deadline:
            paused = client("status", *base)[1][0]["paused"]
            time.sleep(0.2)
        assert paused
        tick = client("status", *base)[1][0]["tick"]
        code, rows = client("resume", *base)
        assert code == 0 and rows[0]["accepted"] is True
        data = finish(proc, report)
        assert data["outcome"] == "completed" and data["safe"] is True, data["reasons"]
        assert data["ticks"] > tick
    finally:
        proc.kill()
