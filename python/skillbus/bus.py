"""``Bus``: a Zenoh session on a skillbus namespace, configured as the Rust processes are.

Zero configuration works as it does for ``skillbus`` itself: peer mode, no multicast, and the
well-known loopback port 7447 — the first process to start listens on it, every other one
connects to it (retrying) and the peers learn each other by gossip. With ``connect`` or
``listen`` endpoints, or a Zenoh configuration file, those are used instead.

Keys are ``skillbus/{namespace}/...``; requests and replies are CBOR with the schema in the
encoding. A refused request raises ``RemoteError`` with the responder's reason (the text a
Rust client gets); silence raises ``Timeout``; nobody serving raises ``NoResponder``.
"""

from __future__ import annotations

import json
import os
import socket
import threading
import time
from typing import Callable, Optional, Type, TypeVar

import zenoh

from .errors import DecodeError, NoResponder, RemoteError, Timeout
from .messages import Message, ProcessInfo

M = TypeVar("M", bound=Message)

WELL_KNOWN = "tcp/127.0.0.1:7447"


def _well_known_is_free(endpoint: str) -> bool:
    host, port = endpoint.removeprefix("tcp/").rsplit(":", 1)
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        s.bind((host, int(port)))
        return True
    except OSError:
        return False
    finally:
        s.close()


def config(connect=(), listen=(), zenoh_config: Optional[str] = None,
           well_known: str = WELL_KNOWN) -> zenoh.Config:
    """The Zenoh configuration of a skillbus process (see the module's documentation)."""
    conf = zenoh.Config.from_file(zenoh_config) if zenoh_config else zenoh.Config()
    if not zenoh_config:
        conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    connect, listen = list(connect), list(listen)
    if not connect and not listen and not zenoh_config:
        if _well_known_is_free(well_known):
            listen = [well_known, "tcp/127.0.0.1:0"]
        else:
            listen, connect = ["tcp/127.0.0.1:0"], [well_known]
    if listen:
        conf.insert_json5("listen/endpoints", json.dumps(listen))
        conf.insert_json5("listen/exit_on_failure", "false")
    if connect:
        conf.insert_json5("connect/endpoints", json.dumps(connect))
        conf.insert_json5("connect/exit_on_failure", "false")
        conf.insert_json5("connect/retry",
                          "{ period_init_ms: 200, period_max_ms: 2000, period_increase_factor: 2 }")
    return conf


class Bus:
    """A session on one namespace. Use as a context manager, or call ``close()``."""

    def __init__(self, namespace: str = "default", connect=(), listen=(),
                 zenoh_config: Optional[str] = None):
        namespace = os.environ.get("SKILLBUS_NAMESPACE", namespace)
        self.namespace = namespace
        self.session = zenoh.open(config(connect, listen, zenoh_config,
                                         os.environ.get("SKILLBUS_WELL_KNOWN", WELL_KNOWN)))
        self._keep = []

    def __enter__(self) -> "Bus":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        for d in self._keep:
            try:
                d.undeclare()
            except Exception:
                pass
        self._keep.clear()
        self.session.close()

    def key(self, rest: str) -> str:
        """``skillbus/{namespace}/{rest}``."""
        return f"skillbus/{self.namespace}/{rest}"

    def relative(self, key: str) -> Optional[str]:
        prefix = f"skillbus/{self.namespace}/"
        return key[len(prefix):] if key.startswith(prefix) else None

    def settle(self, seconds: float = 1.0) -> None:
        """Waits for the peers to be met (a fresh session learns them by gossip)."""
        deadline = time.monotonic() + seconds
        last, stable = -1, 0
        while time.monotonic() < deadline:
            n = len(list(self.session.info.peers_zid()))
            stable = stable + 1 if n == last and n > 0 else 0
            if stable >= 3:
                return
            last = n
            time.sleep(0.05)

    # Publishing and subscribing.

    def put(self, rest: str, msg: Message) -> None:
        self.session.put(self.key(rest), msg.encode(), encoding=msg.encoding())

    def put_raw(self, rest: str, payload: bytes, encoding: str) -> None:
        """Publishes bytes as they are (for tests of what others do with bad input)."""
        self.session.put(self.key(rest), payload, encoding=encoding)

    def subscribe(self, rest: str, cls: Type[M], callback: Callable[[str, M], None],
                  on_bad: Optional[Callable[[str, Exception], None]] = None):
        """Calls ``callback(relative_key, message)`` for each ``cls`` put on ``rest`` (a key
        expression); what does not decode goes to ``on_bad`` (default: dropped)."""

        def handler(sample: zenoh.Sample) -> None:
            key = self.relative(str(sample.key_expr)) or str(sample.key_expr)
            try:
                msg = cls.decode(sample.payload.to_bytes(), str(sample.encoding), key)
            except DecodeError as e:
                if on_bad:
                    on_bad(key, e)
                return
            callback(key, msg)

        sub = self.session.declare_subscriber(self.key(rest), handler)
        self._keep.append(sub)
        return sub

    # Queries.

    def get(self, rest: str, cls: Type[M], body: Optional[Message] = None,
            timeout: float = 5.0) -> M:
        """The first reply to a query on ``rest`` (a key, optionally ``?params``)."""
        key = self.key(rest)
        kwargs = {}
        if body is not None:
            kwargs = {"payload": body.encode(), "encoding": body.encoding()}
        replies = self.session.get(key, target=zenoh.QueryTarget.BEST_MATCHING,
                                   timeout=timeout, express=True, **kwargs)
        return first_reply(replies, key, cls, time.monotonic(), timeout)

    def querier(self, rest: str, cls: Type[M], timeout: float = 5.0) -> "Querier":
        """A declared querier on ``rest``: the same as ``get`` for repeated requests, faster."""
        q = self.session.declare_querier(self.key(rest), target=zenoh.QueryTarget.BEST_MATCHING,
                                         timeout=timeout, express=True)
        self._keep.append(q)
        return Querier(q, self.key(rest), cls, timeout)

    def get_waiting(self, rest: str, cls: Type[M], body: Optional[Message] = None,
                    wait: float = 10.0, timeout: float = 5.0) -> M:
        """``get``, asked again while nothing serves the key, for up to ``wait`` seconds."""
        deadline = time.monotonic() + wait
        while True:
            try:
                return self.get(rest, cls, body, min(timeout, max(0.1, deadline - time.monotonic())))
            except (NoResponder, Timeout):
                if time.monotonic() >= deadline:
                    raise
                time.sleep(0.05)

    def serve(self, rest: str, request: Optional[Type[Message]],
              handler: Callable[[Optional[Message]], Message], complete: bool = False):
        """Answers queries on ``rest`` with ``handler(body)``; a body that does not decode, or
        a handler that raises ``ValueError``, gets an error reply with the reason."""

        def on_query(query: zenoh.Query) -> None:
            body = None
            if request is not None and query.payload is not None:
                try:
                    body = request.decode(query.payload.to_bytes(), str(query.encoding),
                                          str(query.key_expr))
                except DecodeError as e:
                    query.reply_err(f"invalid request: {e.reason}", encoding="text/plain")
                    return
            try:
                reply = handler(body)
            except ValueError as e:
                query.reply_err(str(e), encoding="text/plain")
                return
            query.reply(self.key(rest), reply.encode(), encoding=reply.encoding())

        q = self.session.declare_queryable(self.key(rest), on_query, complete=complete)
        self._keep.append(q)
        return q

    # Presence.

    def announce(self, role: str, instance: Optional[str] = None,
                 serves=()) -> "Presence":
        """Declares this process alive as ``role``/``instance`` (``skillbus ps`` lists it)."""
        host = socket.gethostname()
        instance = instance or f"{host}-{os.getpid()}"
        for c in "/*$?# ":
            instance = instance.replace(c, "_")
        info = ProcessInfo(role=role, instance=instance, host=host, pid=os.getpid(),
                           started_ms=int(time.time() * 1000), version="python",
                           serves=list(serves))
        rest = f"alive/{role}/{instance}"
        token = self.session.liveliness().declare_token(self.key(rest))
        self._keep.append(token)
        self.serve(rest, None, lambda _body: info)
        return Presence(info, token)

    def processes(self, timeout: float = 2.0) -> list:
        """The live processes of the namespace, with what each says of itself."""
        alive = {}
        for reply in self.session.liveliness().get(self.key("alive/**"), timeout=timeout):
            if reply.ok is not None:
                rest = self.relative(str(reply.ok.key_expr)) or ""
                parts = rest.split("/")
                if len(parts) == 3:
                    alive[rest] = (parts[1], parts[2], None)
        if alive:
            replies = self.session.get(self.key("alive/**"), target=zenoh.QueryTarget.ALL,
                                       consolidation=zenoh.ConsolidationMode.NONE, timeout=timeout)
            for reply in replies:
                if reply.ok is None:
                    continue
                rest = self.relative(str(reply.ok.key_expr)) or ""
                if rest in alive:
                    try:
                        info = ProcessInfo.decode(reply.ok.payload.to_bytes(), str(reply.ok.encoding), rest)
                    except DecodeError:
                        continue
                    alive[rest] = (alive[rest][0], alive[rest][1], info)
        return [v for _, v in sorted(alive.items())]


def first_reply(replies, key: str, cls, start: float, timeout: float):
    """The first good reply decoded; else the responder's error, a timeout, or no responder."""
    remote = None
    for reply in replies:
        if reply.ok is not None:
            return cls.decode(reply.ok.payload.to_bytes(), str(reply.ok.encoding), key)
        message = reply.err.payload.to_string()
        if message != "Timeout":
            remote = message
    if remote is not None:
        raise RemoteError(key, remote)
    if time.monotonic() - start + 0.005 >= timeout:
        raise Timeout(key, timeout)
    raise NoResponder(key)


class Querier:
    """Repeated requests to one key (``Bus.querier``)."""

    def __init__(self, querier, key: str, cls, timeout: float):
        self._q, self.key, self.cls, self.timeout = querier, key, cls, timeout

    def call(self, body: Optional[Message] = None):
        kwargs = {} if body is None else {"payload": body.encode(), "encoding": body.encoding()}
        return first_reply(self._q.get(**kwargs), self.key, self.cls, time.monotonic(),
                           self.timeout)


class Presence:
    """This process's presence; ``withdraw()`` (or exiting) ends it."""

    def __init__(self, info: ProcessInfo, token):
        self.info, self._token = info, token
        self._lock = threading.Lock()

    def serves(self, what: str) -> None:
        with self._lock:
            if what not in self.info.serves:
                self.info.serves.append(what)

    def withdraw(self) -> None:
        self._token.undeclare()
