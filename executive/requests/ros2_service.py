"""The executive's commands as ROS 2 services, declared the way rmw_zenoh lays
out a service on Zenoh, so that a ROS 2 node using rmw_zenoh can call
`ros2 service call /kitchen_executive/abort std_srvs/srv/Trigger`.

rmw_zenoh's documented layout, which this follows (checked on loopback against
that layout, not against a ROS 2 install):
- the service is a queryable on `<domain>/<service name without its leading
  slash>/<type>/<type hash>`;
- a liveliness token per node (`NN`) and per service server (`SS`) under
  `@ros2_lv/<domain>/<session id>/<node id>/<entity id>/...`, with `/` in names
  written `%`;
- request and reply are CDR (little endian, with the 4-byte encapsulation
  header), each with an attachment of Zenoh-serialized (int64 sequence number,
  int64 timestamp in ns, 16-byte client gid); the reply repeats the request's
  sequence number and gid.

A Trigger request carries no fields, so it cannot carry the run's token: when
a token is set these services refuse every call (Zenoh's own user/password
authentication, set in the config file, is the way to guard them then).
"""

from __future__ import annotations

import contextlib
import json
import threading
import time
from collections.abc import Callable
from typing import Any

import zenoh
import zenoh.ext as zext
from zenoh.handlers import RingChannel

from behaviours.interruptions import RequestSource
from executive.requests.trigger_types import TriggerRequest, TriggerResponse
from executive.requests.zenoh_keys import COMMANDS, DEFAULT_ROBOT

NODE_NAME = "kitchen_executive"
TRIGGER_TYPE = "std_srvs::srv::dds_::Trigger_"
# The REP-2011 hash of std_srvs/srv/Trigger, as ROS 2 (Iron and later) generates it.
TRIGGER_HASH = "RIHS01_eeff2cd6fa5ad9d27cdf4dec64818317839b62f212a91e6b5304b634b2062c5f"
SERVICE_QOS = "::,10:,:,:,,"  # services' default QoS: keep last 10, the rest as rmw's default
ADMIN_SPACE = "@ros2_lv"
SERVICE_RING = 10  # a ROS 2 service's default queue depth
GID_SIZE = 16
Attachment = tuple[zext.Int64, zext.Int64, tuple[(zext.UInt8,) * GID_SIZE]]  # type: ignore[misc]


def mangle(name: str) -> str:
    return name.replace("/", "%")


def node_namespace(robot: str) -> str:
    """`/` for a lone robot, `/<robot>` for a named one (a fleet's services differ)."""
    return "/" if robot == DEFAULT_ROBOT else f"/{robot}"


def service_name(robot: str, cmd: str) -> str:
    ns = node_namespace(robot)
    return f"{ns.rstrip('/')}/{NODE_NAME}/{cmd}"


def service_key(domain: int, name: str) -> str:
    return f"{domain}/{name.strip('/')}/{TRIGGER_TYPE}/{TRIGGER_HASH}"


def node_token(domain: int, zid: str, node_id: int, namespace: str) -> str:
    return f"{ADMIN_SPACE}/{domain}/{zid}/{node_id}/{node_id}/NN/%/{mangle(namespace)}/{NODE_NAME}"


def service_token(domain: int, zid: str, node_id: int, entity_id: int, namespace: str,
                  name: str) -> str:
    return (f"{ADMIN_SPACE}/{domain}/{zid}/{node_id}/{entity_id}/SS/%/{mangle(namespace)}/"
            f"{NODE_NAME}/{mangle(name)}/{TRIGGER_TYPE}/{TRIGGER_HASH}/{SERVICE_QOS}")


def encode_attachment(sequence: int, timestamp_ns: int, gid: bytes) -> bytes:
    return zext.z_serialize((zext.Int64(sequence), zext.Int64(timestamp_ns),
                             tuple(zext.UInt8(b) for b in gid))).to_bytes()


def decode_attachment(data: bytes) -> tuple[int, int, bytes]:
    """(sequence number, timestamp, gid); raise ValueError when malformed."""
    try:
        sequence, stamp, gid = zext.z_deserialize(Attachment, zenoh.ZBytes(data))
    except zext.ZDeserializeError as err:
        raise ValueError("not an rmw_zenoh request attachment") from err
    return int(sequence), int(stamp), bytes(gid)


Command = Callable[..., dict[str, Any]]


class Ros2Services:
    """abort, drop and status as Trigger services on an open session; `command`
    answers them (ZenohLink.command, which checks the token)."""

    def __init__(self, session: zenoh.Session, robot: str, domain: int,
                 command: Command) -> None:
        self.session = session
        self.robot = robot
        self.domain = domain
        self.command = command
        self.namespace = node_namespace(robot)
        self._declared: list[Any] = []
        self._threads: list[threading.Thread] = []
        self.keys: dict[str, str] = {}
        self.tokens: list[str] = []

    def start(self) -> None:
        zid = str(self.session.info.zid())
        node_id = 0
        self.tokens.append(node_token(self.domain, zid, node_id, self.namespace))
        for entity_id, cmd in enumerate(COMMANDS, start=1):
            name = service_name(self.robot, cmd)
            key = service_key(self.domain, name)
            self.keys[cmd] = key
            queryable = self.session.declare_queryable(key, RingChannel(SERVICE_RING),
                                                       complete=True)
            self._declared.append(queryable)
            self.tokens.append(service_token(self.domain, zid, node_id, entity_id,
                                             self.namespace, name))
            thread = threading.Thread(target=self._serve, args=(queryable, cmd, key),
                                      name=f"ros2-{cmd}", daemon=True)
            thread.start()
            self._threads.append(thread)
        for token in self.tokens:
            self._declared.append(self.session.liveliness().declare_token(token))

    def stop(self) -> None:
        for declared in reversed(self._declared):
            with contextlib.suppress(Exception):
                declared.undeclare()
        for thread in self._threads:
            thread.join(timeout=1.0)

    def _serve(self, queryable: zenoh.Queryable, cmd: str, key: str) -> None:
        while True:
            try:
                query = queryable.handler.recv()
            except zenoh.ZError:
                return
            with query:
                try:
                    self._answer(query, cmd, key)
                except Exception as err:  # a fault here must not end the service
                    with contextlib.suppress(zenoh.ZError):
                        query.reply_err(f"internal error: {str(err)[:200]}")

    def _answer(self, query: zenoh.Query, cmd: str, key: str) -> None:
        try:
            sequence, _, gid = decode_attachment(
                query.attachment.to_bytes() if query.attachment is not None else b"")
            TriggerRequest.deserialize(query.payload.to_bytes() if query.payload else b"")
        except Exception as err:  # a malformed request: say so, change nothing
            with contextlib.suppress(zenoh.ZError):
                query.reply_err(f"not a std_srvs/srv/Trigger request: {str(err)[:200]}")
            return
        reply = self.command(cmd, None, source=RequestSource.ROS2)
        response = TriggerResponse(success=bool(reply["ok"]), message=json.dumps(reply))
        with contextlib.suppress(zenoh.ZError):
            query.reply(key, response.serialize(),
                        attachment=encode_attachment(sequence, time.time_ns(), gid))
