"""The warm planning worker (planning.worker): same plans as the driver, deadlines, no leaks."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from benchmarks.generated_scenes import generated_scene
from planning import fast_downward
from planning.domain import DOMAIN_PATH, PROBLEMS_DIR
from planning.fast_downward import PlanStatus
from planning.mapper import map_world
from planning.worker import PlanningWorker


def _generated(n: int, seed: int) -> str:
    scene = generated_scene(n, seed=seed, held=1, open_doors=0.3)
    return map_world(scene.world, scene.types, scene.scope).text


PROBLEMS = {
    "paper_fetch_bowl": (PROBLEMS_DIR / "paper_fetch_bowl.pddl").read_text(),
    "paper_cut_onion": (PROBLEMS_DIR / "paper_cut_onion.pddl").read_text(),
    "gen-10": _generated(10, 10),
    "gen-25": _generated(25, 25),
}


@pytest.fixture()
def worker():
    w = PlanningWorker()
    yield w
    w.close()


def _descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        parent = todo.pop()
        for entry in Path("/proc").iterdir():
            if not entry.name.isdigit():
                continue
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == parent:
                out.append(int(entry.name))
                todo.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_worker_plans_equal_the_driver_plans(worker, name):
    text = PROBLEMS[name]
    driver = fast_downward.plan(DOMAIN_PATH, text, 60, use_worker=False)
    first = worker.plan(DOMAIN_PATH, text, 60)
    second = worker.plan(DOMAIN_PATH, text, 60)  # fresh translator state each time
    assert driver.via == "driver" and first.via == "worker"
    assert driver.status is first.status is second.status is PlanStatus.SOLVED
    assert first.actions == driver.actions == second.actions
    assert first.cost == driver.cost and first.exit_code == driver.exit_code == 0
    assert "Solution found" in first.stdout_tail


def test_search_options_and_domain_text_and_anytime(worker):
    text = PROBLEMS["paper_cut_onion"]
    ff = ("--search", "lazy_greedy([ff()],cost_type=one)")
    a = fast_downward.plan(DOMAIN_PATH, text, 60, search=ff, use_worker=False)
    b = worker.plan(None, text, 60, search=ff, domain_text=DOMAIN_PATH.read_text())
    assert a.actions == b.actions and b.solved
    c = fast_downward.plan(DOMAIN_PATH, text, 60, alias="seq-sat-lama-2011", improve_s=1.0,
                           use_worker=False)
    d = worker.plan(DOMAIN_PATH, text, 60, alias="seq-sat-lama-2011", improve_s=1.0)
    assert d.solved and d.plans_found == c.plans_found and d.cost == c.cost
    assert d.actions == c.actions


def test_statuses_match_the_driver(worker):
    bad = PROBLEMS["paper_cut_onion"].replace("(:init", "(:init (at nothing-here floor)", 1)
    assert worker.plan(DOMAIN_PATH, bad, 30).status is fast_downward.plan(
        DOMAIN_PATH, bad, 30, use_worker=False).status
    r = worker.plan(DOMAIN_PATH, PROBLEMS["paper_cut_onion"], 30, alias="no-such-alias")
    assert r.status is PlanStatus.INPUT_ERROR


def test_fifty_requests_leave_one_worker_process(worker):
    text = PROBLEMS["paper_fetch_bowl"]
    worker.start()
    pid = worker.pid
    for _ in range(50):
        assert worker.plan(DOMAIN_PATH, text, 30).solved
    assert worker.pid == pid and worker.restarts == 0
    assert [p for p in _descendants(pid) if _alive(p)] == []
    worker.close()
    assert worker.pid is None and not _alive(pid)


def test_a_launched_worker_starts_at_once_and_plans_as_the_driver(worker):
    worker.launch(DOMAIN_PATH)  # no wait: it imports and parses on its own
    pid = worker.pid
    assert pid is not None
    worker.launch(DOMAIN_PATH)
    assert worker.pid == pid  # idempotent
    text = PROBLEMS["paper_cut_onion"]
    first = worker.plan(DOMAIN_PATH, text, 60)
    assert first.solved and first.via == "worker" and worker.pid == pid
    assert first.actions == fast_downward.plan(DOMAIN_PATH, text, 60, use_worker=False).actions
    assert worker.restarts == 0


def test_deadline_kills_the_search_and_the_worker_recovers(worker, tmp_path):
    big = _generated(200, 3)
    start = time.perf_counter()
    r = worker.plan(DOMAIN_PATH, big, 0.3, tmp_parent=tmp_path)
    assert r.status is PlanStatus.TIMEOUT and r.exit_code is None
    assert time.perf_counter() - start < 2.0
    assert list(tmp_path.iterdir()) == []
    assert [p for p in _descendants(worker.pid) if _alive(p)] == []
    assert worker.plan(DOMAIN_PATH, PROBLEMS["paper_fetch_bowl"], 30).solved


def _after(calls: int):
    """A cancel that turns true at its `calls`-th question (not at a time)."""
    asked = [0]

    def cancel() -> bool:
        asked[0] += 1
        return asked[0] >= calls

    return cancel


def test_a_cancelled_request_stops_and_the_worker_stays_warm(worker, tmp_path):
    big = _generated(200, 3)
    worker.start()
    pid = worker.pid
    r = worker.plan(DOMAIN_PATH, big, 30, tmp_parent=tmp_path, cancel=_after(2))
    assert not r.solved and r.exit_code is None  # killed, not ended
    assert list(tmp_path.iterdir()) == []
    assert [p for p in _descendants(pid) if _alive(p)] == []
    again = worker.plan(DOMAIN_PATH, PROBLEMS["paper_fetch_bowl"], 30)
    assert again.solved and worker.pid == pid and worker.restarts == 0
    # a cancel that arrives after its request ended is stale: the next request runs
    worker._proc.stdin.write(b'{"cancel": true}\n')
    worker._proc.stdin.flush()
    late = worker.plan(DOMAIN_PATH, PROBLEMS["paper_cut_onion"], 30)
    assert late.solved and late.stopped is None and worker.pid == pid


def test_the_driver_call_is_cancelled_too():
    big = _generated(200, 3)
    r = fast_downward.plan(DOMAIN_PATH, big, 30, use_worker=False, cancel=_after(3))
    assert r.status is PlanStatus.TIMEOUT and r.via == "driver"


def test_a_killed_worker_is_crashed_and_restarted(worker):
    big = _generated(200, 3)
    worker.start()
    pid = worker.pid
    threading.Timer(0.2, os.kill, (pid, signal.SIGKILL)).start()
    r = worker.plan(DOMAIN_PATH, big, 10)
    assert r.status is PlanStatus.CRASHED
    assert worker.plan(DOMAIN_PATH, PROBLEMS["paper_fetch_bowl"], 30).solved
    assert worker.pid != pid and worker.restarts == 1


def test_a_busy_worker_hands_the_call_to_the_driver():
    texts = [PROBLEMS["paper_cut_onion"]] * 3
    results: list[fast_downward.PlanResult] = []
    threads = [threading.Thread(target=lambda t=t: results.append(
        fast_downward.plan(DOMAIN_PATH, t, 30))) for t in texts]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(r.solved for r in results)
    assert len({tuple(r.actions) for r in results}) == 1


@pytest.mark.parametrize(("n", "scope"), [(10, "relevant"), (25, "relevant"), (25, "all")])
def test_pruned_mapping_plans_are_valid_on_the_full_problem(n, scope):
    from benchmarks.scaling import relevant_scope, scaling_scene
    from planning.check import check_plan
    from planning.cleanup import plan_cleanup

    scene = scaling_scene(n)
    items = relevant_scope(scene) if scope == "relevant" else set(scene.world.items)
    full = map_world(scene.world, scene.types, items)
    pruned = map_world(scene.world, scene.types, items, prune_stowed=True, prune_ranks=True,
                       prune_objects=True)
    assert len(pruned.init) < len(full.init) and len(pruned.text) < len(full.text)
    result = plan_cleanup(pruned, 60, improve_s=0.0)
    assert result.solved
    assert check_plan(full, result.actions).ok
    assert check_plan(full, result.actions, use_val=None).ok  # VAL too, when installed
