"""`python -m executive abort`: send one command to a running executive."""

from __future__ import annotations

import json
import os
import socket

from executive.requests.abort_sources import TOKEN_ENV, parse_host_port

DEFAULT_PORT = 7878


def send_command(host: str, port: int, cmd: str, timeout: float = 5.0,
                 token: str | None = None) -> dict:
    """One request, one JSON reply; raise OSError/ValueError on failure."""
    message: dict[str, str] = {"cmd": cmd}
    if token:
        message["token"] = token
    with socket.create_connection((host, port), timeout=timeout) as conn:
        conn.sendall((json.dumps(message) + "\n").encode())
        buffer = b""
        while b"\n" not in buffer:
            chunk = conn.recv(4096)
            if not chunk:
                break
            buffer += chunk
    line = buffer.split(b"\n", 1)[0]
    if not line:
        raise ValueError("the executive closed the connection without answering")
    return json.loads(line)


def main_abort(to: str, kind: str, token: str | None = None) -> int:
    try:
        host, port = parse_host_port(to)
    except ValueError as err:
        print(f"abort: {err}")
        return 2
    try:
        reply = send_command(host, port, kind, token=token or os.environ.get(TOKEN_ENV))
    except (OSError, ValueError) as err:
        print(f"abort: no executive answered at {host}:{port}: {err}")
        return 1
    print(json.dumps(reply))
    return 0 if reply.get("ok") else 1
