"""The bench's remote section: one paced run with `--zenoh` and `--groot2`,
talked to by a client in another process, which measures the Zenoh status
query's round trip and Groot2's status request's, then sends FLOOD queries
as fast as it can; the run records when each tick starts, so the tick period
while the flood arrives and the normal one come from the same run.

    python -m executive.tools.bench_remote --client ENDPOINT GROOT2_PORT N   (the client side)
"""

from __future__ import annotations

import itertools
import json
import socket
import statistics
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

FLOOD = 1000
ROUND_TRIPS = 50
ROBOT = "abe"  # the default kitchen's robot (AbeSim's Abe): `robot` also picks it in the scene
SPEED = 10.0  # paced like the paper section's tick-period run
WAIT_S = 30.0  # for the run to appear, and for the flood's replies


class TickClock:
    """A RunView that keeps when each tick started (time.monotonic, which
    every process on the machine shares)."""

    def __init__(self) -> None:
        self.starts: list[float] = []

    def start(self, root: Any, ctx: Any) -> None:
        pass

    def tick(self, root: Any, ctx: Any) -> None:
        self.starts.append(time.monotonic())

    def line(self, text: str) -> None:
        pass

    def stop(self) -> None:
        pass


def _free_port_pair() -> int:
    for _ in range(50):
        with socket.socket() as a:
            a.bind(("127.0.0.1", 0))
            port = a.getsockname()[1]
        try:
            with socket.socket() as b:
                b.bind(("127.0.0.1", port + 1))
            return port
        except OSError:
            continue
    raise RuntimeError("no free loopback port pair")


def _periods(starts: list[float], lo: float, hi: float) -> list[float]:
    return [(b - a) * 1000 for a, b in itertools.pairwise(starts) if lo <= a <= hi]


def _summary(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "max": None, "n": 0}
    return {"median": statistics.median(values), "max": max(values), "n": len(values)}


def bench_remote(flood: int = FLOOD) -> dict[str, Any]:
    from executive.bundled import RECIPES_DIR
    from executive.inputs.recipe import load_recipe
    from executive.requests.zenoh_keys import ZenohOptions
    from executive.runner import RunOptions, run_recipe

    port = _free_port_pair()
    zenoh_port = _free_port_pair()
    endpoint = f"tcp/127.0.0.1:{zenoh_port}"
    clock = TickClock()
    client = subprocess.Popen([sys.executable, "-m", "executive.tools.bench_remote", "--client",
                               endpoint, str(port), str(flood)],
                              stdout=subprocess.PIPE, text=True)
    try:
        options = RunOptions(zenoh=ZenohOptions(endpoint=endpoint), groot2=port, robot=ROBOT,
                             speed=SPEED, view=clock, echo=None, keyboard=False, signals=False)
        result = run_recipe(load_recipe(Path(RECIPES_DIR / "onion_salad.yaml")), options)
        out, _ = client.communicate(timeout=WAIT_S)
    finally:
        if client.poll() is None:
            client.kill()
            client.wait()
    measured = json.loads(out.strip().splitlines()[-1]) if out.strip() else {}
    if "flood_start" not in measured:
        return {"error": measured.get("error", "the client measured nothing"),
                "outcome": result.report["outcome"]}
    lo, hi = measured["flood_start"], measured["flood_done"]
    first = clock.starts[min(20, len(clock.starts) - 1)] if clock.starts else 0.0
    normal = _periods(clock.starts, first, measured["quiet_until"])
    return {"speed": SPEED, "flood": flood, "answered": measured["answered"],
            "flood_s": hi - lo, "zenoh_rtt_ms": measured["zenoh_rtt_ms"],
            "groot2_rtt_ms": measured["groot2_rtt_ms"],
            "tick_period_ms": _summary(normal),
            "tick_period_flood_ms": _summary(_periods(clock.starts, lo, hi)),
            "outcome": result.report["outcome"]}


def print_table(r: dict[str, Any]) -> None:
    if "error" in r:
        print(f"remote: {r['error']}")
        return

    def ms(s: dict[str, float | None]) -> str:
        return "-" if s["median"] is None else f"{s['median']:.2f} ms (max {s['max']:.2f})"

    print(f"remote: zenoh status query round trip {r['zenoh_rtt_ms']['median']:.2f} ms "
          f"(max {r['zenoh_rtt_ms']['max']:.2f}), groot2 status request "
          f"{r['groot2_rtt_ms']['median']:.2f} ms (max {r['groot2_rtt_ms']['max']:.2f})")
    print(f"remote: at {r['speed']:g}x real time the tick period is {ms(r['tick_period_ms'])}, "
          f"{ms(r['tick_period_flood_ms'])} while {r['flood']} queries arrive "
          f"({r['answered']} answered, the rest dropped by the bounded queue; "
          f"{r['flood_s']:.2f} s)")


# -- the client, in its own process ------------------------------------------

def _client(endpoint: str, groot2_port: int, flood: int) -> dict[str, Any]:
    import zenoh
    import zmq

    from executive.requests.zenoh_keys import RobotKeys, ZenohOptions
    from executive.tools.fleet import client_session

    deadline = time.monotonic() + WAIT_S
    s = None
    while s is None and time.monotonic() < deadline:
        try:
            s = client_session(ZenohOptions(endpoint=endpoint))
        except OSError:
            time.sleep(0.1)
    if s is None:
        return {"error": f"no run at {endpoint}"}
    keys = RobotKeys(ROBOT)
    while time.monotonic() < deadline and not [
            r for r in s.liveliness().get(keys.alive, timeout=1.0) if r.ok is not None]:
        time.sleep(0.05)
    time.sleep(0.5)  # some normal ticks first
    quiet_until = time.monotonic()
    rtt = []
    for _ in range(ROUND_TRIPS):
        t0 = time.perf_counter()
        replies = [r for r in s.get(keys.command("status"), timeout=2.0) if r.ok is not None]
        if replies:
            rtt.append((time.perf_counter() - t0) * 1000)
    context = zmq.Context()
    req = context.socket(zmq.REQ)
    req.setsockopt(zmq.LINGER, 0)
    req.setsockopt(zmq.RCVTIMEO, 2000)
    req.connect(f"tcp://127.0.0.1:{groot2_port}")
    groot = []
    for i in range(ROUND_TRIPS):
        t0 = time.perf_counter()
        req.send(struct.pack("<BBI", 2, ord("S"), i))
        try:
            req.recv_multipart()
        except zmq.Again:
            break
        groot.append((time.perf_counter() - t0) * 1000)
    req.close()
    context.term()
    answered = 0
    last_reply = 0.0
    lock = threading.Lock()
    done = threading.Event()

    def on_reply(reply: zenoh.Reply) -> None:
        nonlocal answered, last_reply
        if reply.ok is not None:
            with lock:
                answered += 1
                last_reply = time.monotonic()
                if answered == flood:
                    done.set()

    start = time.monotonic()
    for _ in range(flood):
        s.get(keys.command("status"), on_reply, timeout=2.0)
    sent = time.monotonic()
    done.wait(timeout=3.0)
    s.close()
    with lock:
        finished = max(sent, last_reply)
    return {"quiet_until": quiet_until, "flood_start": start, "flood_done": finished,
            "answered": answered,
            "zenoh_rtt_ms": _summary(rtt), "groot2_rtt_ms": _summary(groot)}


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "--client":
        print(json.dumps(_client(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))), flush=True)
        sys.exit(0)
    print(__doc__)
    sys.exit(2)
