"""The abort channel under bad input and load: every line gets one reply,
nothing but the documented commands has an effect, a token is enforced when
set, and floods, slow clients and garbage never stop the run."""

from __future__ import annotations

import json
import socket
import threading
import time

from hypothesis import given, settings
from hypothesis import strategies as st
from scenario_helpers import recipe, run_quietly

from executive.requests.abort_sources import AbortQueue, SocketSource


def _source(**kwargs) -> tuple[AbortQueue, SocketSource]:
    inbox = AbortQueue()
    return inbox, SocketSource(inbox, "127.0.0.1", 0, lambda: {"tick": 1}, **kwargs)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=5000))
def test_any_bytes_get_one_reply_and_only_commands_act(line: bytes) -> None:
    inbox, source = _source()
    try:
        reply = source.handle_line(line)
    finally:
        source.stop()
    assert isinstance(reply, dict) and isinstance(reply["ok"], bool)
    json.dumps(reply)  # a reply is always serialisable
    requests = inbox.drain()
    if requests:
        assert reply["ok"] and json.loads(line)["cmd"] in ("abort", "drop")


@settings(max_examples=200, deadline=None)
@given(st.recursive(st.none() | st.booleans() | st.integers() | st.text(max_size=20),
                    lambda inner: st.lists(inner, max_size=4)
                    | st.dictionaries(st.text(max_size=8), inner, max_size=4),
                    max_leaves=20))
def test_any_json_value_is_answered(value: object) -> None:
    inbox, source = _source()
    try:
        reply = source.handle_line(json.dumps(value).encode())
    finally:
        source.stop()
    is_command = isinstance(value, dict) and value.get("cmd") in ("abort", "drop", "status")
    assert reply["ok"] is is_command
    assert bool(inbox.drain()) is (is_command and value["cmd"] != "status")


def test_deeply_nested_json_is_an_error_reply() -> None:
    _, source = _source()
    try:
        assert source.handle_line(b"[" * 4000)["ok"] is False
    finally:
        source.stop()


def test_token_is_required_when_set() -> None:
    inbox, source = _source(token="s3cret")
    try:
        assert source.handle_line(b'{"cmd": "abort"}') == {
            "ok": False, "error": "missing or wrong token"}
        assert source.handle_line(b'{"cmd": "abort", "token": "guess"}')["ok"] is False
        assert source.handle_line(b'{"cmd": "status", "token": 7}')["ok"] is False
        assert not inbox.drain()
        assert source.handle_line(b'{"cmd": "abort", "token": "s3cret"}')["ok"] is True
        assert [r.kind for r in inbox.drain()] == ["abort"]
    finally:
        source.stop()


def _ask(address: tuple[str, int], payload: bytes, timeout: float = 5.0) -> dict:
    with socket.create_connection(address, timeout=timeout) as conn:
        conn.sendall(payload)
        return json.loads(conn.makefile("rb").readline())


def test_server_survives_floods_garbage_and_slow_clients() -> None:
    inbox, source = _source(max_connections=8, idle_timeout_s=0.5)
    source.start()
    address = source.address
    try:
        assert address[0] == "127.0.0.1"
        slow = [socket.create_connection(address) for _ in range(8)]  # take every slot
        for conn in slow:
            conn.sendall(b'{"cmd": ')  # ... and never finish the line
        refused = _ask(address, b'{"cmd": "status"}\n')
        assert refused == {"ok": False, "error": "too many connections"}
        time.sleep(1.0)  # the idle timeout frees the slots
        for conn in slow:
            conn.close()
        assert _ask(address, b'{"cmd": "status"}\n')["ok"] is True
        assert _ask(address, b"\x00\xff\xfe garbage\n")["ok"] is False
        assert _ask(address, b"x" * 5000)["error"].startswith("line longer")
        for _ in range(1000):  # a thousand connections, one after another
            assert _ask(address, b'{"cmd": "status"}\n')["ok"] is True
        assert not inbox.drain()
        assert _ask(address, b'{"cmd": "drop"}\n')["ok"] is True
        assert [r.kind for r in inbox.drain()] == ["drop"]
    finally:
        source.stop()


def test_run_keeps_ticking_under_attack_and_still_hears_the_abort() -> None:
    stop = threading.Event()

    def attack(address: tuple[str, int]) -> None:
        def flood() -> None:
            while not stop.is_set():
                try:
                    with socket.create_connection(address, timeout=1) as conn:
                        conn.sendall(b"\xde\xad" * 100 + b"\n" + b"{" * 5000)
                except OSError:
                    pass

        threading.Thread(target=flood, daemon=True).start()

        def abort_later() -> None:
            time.sleep(0.5)
            for _ in range(50):  # the flood may hold slots: try until heard
                try:
                    if _ask(address, b'{"cmd": "abort"}\n', timeout=1)["ok"]:
                        return
                except (OSError, ValueError):
                    pass
                time.sleep(0.1)

        threading.Thread(target=abort_later, daemon=True).start()

    try:
        result = run_quietly(recipe("onion_salad", None), listen=("127.0.0.1", 0),
                             on_listening=attack, speed=10.0)
    finally:
        stop.set()
    report = result.report
    assert report["abort"]["source"] == "socket"
    assert report["outcome"] == "aborted" and report["safe"] is True


def test_client_that_disconnects_mid_line_changes_nothing() -> None:
    inbox, source = _source()
    source.start()
    try:
        for partial in (b'{"cmd": "ab', b'{"cmd": "abort"}', b"\xff"):
            with socket.create_connection(source.address, timeout=5) as conn:
                conn.sendall(partial)  # no newline: the line never completes
        time.sleep(0.3)
        assert not inbox.drain()
        assert _ask(source.address, b'{"cmd": "status"}\n')["ok"] is True
    finally:
        source.stop()
