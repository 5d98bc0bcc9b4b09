"""A Foxglove protocol client (subprotocol ``foxglove.sdk.v1``) on the
``websockets`` package: server info, channel advertisements, subscriptions,
binary message data, client publishing and parameters; what the Foxglove app
does, in a few lines. Messages decode with ``ros2msg_cdr`` from the
advertised schemas alone."""

from __future__ import annotations

import itertools
import json
import struct
import threading
import time

from websockets.sync.client import connect

from ros2msg_cdr import Schema

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01  # server binary opcode; also the client's


class FoxgloveClient:
    def __init__(self, url: str = "ws://127.0.0.1:8765", timeout: float = 30.0):
        deadline = time.monotonic() + timeout
        while True:
            try:
                # legacy=True: a connection held beyond one block (websockets >= 17 asks to say so).
                self.ws = connect(url, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=5, legacy=True)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        self.server_info = None
        self.channels: dict[int, dict] = {}  # id -> advertisement
        self.schemas: dict[int, Schema] = {}
        self.statuses: list[dict] = []
        self.parameters: dict[str, list[dict]] = {}  # request id -> parameters
        self.messages: dict[int, list[tuple[int, bytes]]] = {}  # channel -> (log time, CDR)
        self._subs: dict[int, int] = {}  # subscription id -> channel id
        self._ids = itertools.count(1)
        self.lock = threading.Lock()
        # A reader of its own: the client keeps up while the test spins rclpy.
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        try:
            for frame in self.ws:
                with self.lock:
                    self._handle(frame)
        except Exception:  # closed
            pass

    def close(self):
        self.ws.close()

    def pump(self, seconds: float = 0.0, until=None) -> bool:
        """Wait `seconds` or until `until()` holds (checked under the lock)."""
        deadline = time.monotonic() + seconds
        while True:
            with self.lock:
                if until is not None and until():
                    return True
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.02)

    def _handle(self, frame):
        if isinstance(frame, bytes):
            if frame[0] == MESSAGE_DATA:
                sub, log_time = struct.unpack_from("<IQ", frame, 1)
                ch = self._subs.get(sub)
                if ch is not None:
                    self.messages.setdefault(ch, []).append((log_time, frame[13:]))
            return
        msg = json.loads(frame)
        op = msg.get("op")
        if op == "serverInfo":
            self.server_info = msg
        elif op == "advertise":
            for c in msg["channels"]:
                self.channels[c["id"]] = c
                self.schemas[c["id"]] = Schema(c["schemaName"], c["schema"])
        elif op == "status":
            self.statuses.append(msg)
        elif op == "parameterValues":
            self.parameters[msg.get("id", "")] = msg["parameters"]

    def channel(self, topic: str) -> int:
        for cid, c in self.channels.items():
            if c["topic"] == topic:
                return cid
        raise KeyError(f"{topic} not advertised: {sorted(c['topic'] for c in self.channels.values())}")

    def subscribe(self, *topics: str) -> None:
        with self.lock:
            subs = self._subscriptions(topics)
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def _subscriptions(self, topics):
        subs = []
        for t in topics:
            sid = next(self._ids)
            cid = self.channel(t)
            self._subs[sid] = cid
            subs.append({"id": sid, "channelId": cid})
        return subs

    def decoded(self, topic: str) -> list[dict]:
        with self.lock:
            cid = self.channel(topic)
            raw = [m for _, m in self.messages.get(cid, [])]
        return [self.schemas[cid].decode(m) for m in raw]

    def raw(self, topic: str) -> list[bytes]:
        with self.lock:
            return [m for _, m in self.messages.get(self.channel(topic), [])]

    def advertise(self, topic: str, schema_name: str) -> int:
        cid = next(self._ids)
        self.ws.send(json.dumps({"op": "advertise", "channels": [
            {"id": cid, "topic": topic, "encoding": "cdr", "schemaName": schema_name}]}))
        return cid

    def publish(self, client_channel: int, cdr: bytes) -> None:
        self.ws.send(struct.pack("<BI", MESSAGE_DATA, client_channel) + cdr)

    def get_parameters(self, names: list[str], timeout: float = 10.0) -> dict:
        rid = f"get{next(self._ids)}"
        self.ws.send(json.dumps({"op": "getParameters", "parameterNames": names, "id": rid}))
        assert self.pump(timeout, lambda: rid in self.parameters), "no parameterValues"
        return {p["name"]: p.get("value") for p in self.parameters.pop(rid)}

    def subscribe_parameters(self, names: list[str]) -> None:
        self.ws.send(json.dumps({"op": "subscribeParameterUpdates", "parameterNames": names}))

    def pushed_parameters(self, name: str, timeout: float = 10.0):
        """The value of `name` in the next update the server pushes unasked
        (a parameterValues without a request id), or None if none comes."""
        def pushed():
            return any(p["name"] == name for p in self.parameters.get("", []))
        if not self.pump(timeout, pushed):
            return None
        return {p["name"]: p.get("value") for p in self.parameters.pop("")}[name]

    def set_parameters(self, values: dict, timeout: float = 10.0) -> dict:
        rid = f"set{next(self._ids)}"
        params = [{"name": k, "value": v} for k, v in values.items()]
        self.ws.send(json.dumps({"op": "setParameters", "parameters": params, "id": rid}))
        assert self.pump(timeout, lambda: rid in self.parameters), "no parameterValues"
        return {p["name"]: p.get("value") for p in self.parameters.pop(rid)}
