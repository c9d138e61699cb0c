"""The simulator server behind `encdyn serve`: every mosaik connection gets a fresh simulator
(an FmuSimulator: the FMU instances of one site), so one serve can host several sites of a run,
and runs one after another. SIGTERM (or SIGINT) closes the listening socket and every
connection, which frees their instances, and returns."""

from __future__ import annotations

import asyncio
import contextlib
import errno
import functools
import itertools
import os
import signal
import socket
import ssl
import struct
import sys
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, cast

import mosaik_api_v3
from mosaik_api_v3.connection import FAILURE, SUCCESS, encode

from encdyn.distributed.address import Address
from encdyn.distributed.frames import Frames
from encdyn.distributed.tls import HANDSHAKE_TIMEOUT_S, handshake_failure
from encdyn.errors import UserError
from encdyn.limits import limit

READY = "encdyn serve: listening on "  # the line a starter waits for, then where
Log = Callable[[str], None]


class _Session(asyncio.Protocol):
    """The simulator's side of mosaik's protocol on one connection, as mosaik-api-v3 documents
    it: each request a frame [0, id, [method, args, kwargs]], answered in turn with [1, id,
    result] or [2, id, [type, message, traceback...]], until "stop" or the end of the stream; then
    the simulator's finalize. A request is answered in the callback that completes its frame
    (mosaik-api-v3's own loop passes each through two tasks and formats it into a debug line it
    never prints). The simulator never calls back into mosaik, which is all this leaves out."""

    def __init__(self, serving: _Serving, peer: str, tls: bool = False) -> None:
        self.serving, self.peer, self.tls = serving, peer, tls
        self.frames = Frames("a request", limit("SERVE_REQUEST_BYTES"))
        self.closed: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        self.idle: asyncio.TimerHandle | None = None

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        self.transport = cast(asyncio.Transport, transport)  # uvloop's is not a subclass
        say = self.serving.say
        if self.tls:  # its certificate's name: who it is
            cert = transport.get_extra_info("peercert") or {}
            subject = dict(pair[0] for pair in cert.get("subject", ()))
            say(f"connection from {self.peer} (certificate {subject.get('commonName', '?')!r})")
        else:
            say(f"connection from {self.peer}")
        self.sim = self.serving.simulator(lambda text: say(f"{self.peer}: {text}"))
        self.methods = {name: getattr(self.sim, name) for name in ("init", "create", "setup_done", "step",
                        "get_data", *self.sim.meta.get("extra_methods", []))}
        self.serving.sessions.add(self)
        self.loop = asyncio.get_running_loop()
        self.idle_s = limit("SERVE_IDLE_S")
        self.last = self.loop.time()
        self.idle = self.loop.call_later(self.idle_s, self.expire)

    def expire(self) -> None:
        """A connection that sent nothing for the idle limit is closed (one timer, re-armed for
        what is left when requests came meanwhile: a request only notes its time)."""
        left = self.last + self.idle_s - self.loop.time()
        if left > 0:
            self.idle = self.loop.call_later(left, self.expire)
            return
        self.serving.say(f"{self.peer}: session ended: idle for {self.idle_s} s (ENCDYN_MAX_SERVE_IDLE_S)")
        self.transport.close()

    def data_received(self, data: bytes) -> None:
        self.last = self.loop.time()
        try:
            requests = [(msg_id, method, args, kwargs)
                        for _, msg_id, (method, args, kwargs) in self.frames.feed(data)]
        except Exception as exc:  # a broken connection ends this session, never the serve
            self.serving.say(f"{self.peer}: session ended: {type(exc).__name__}: {exc}")
            self.frames.clear()
            self.transport.close()
            return
        for msg_id, method, args, kwargs in requests:
            if method == "stop":
                self.transport.close()
                return
            self.transport.write(self.answer(msg_id, method, args, kwargs))

    def answer(self, msg_id: int, method: str, args: list[Any], kwargs: dict[str, Any]) -> bytes:
        try:
            if method == "init":
                self.sim.time_resolution = kwargs["time_resolution"]
            return encode([SUCCESS, msg_id, self.methods[method](*args, **kwargs)])
        except Exception as exc:  # the simulator's failure travels to the master, as mosaik's does
            return encode([FAILURE, msg_id, [type(exc).__name__, str(exc), *traceback.format_exception(exc)]])

    # a peer that does not read its answers stops this session's reading, so nothing piles up
    def pause_writing(self) -> None:
        self.transport.pause_reading()

    def resume_writing(self) -> None:
        self.transport.resume_reading()

    def connection_lost(self, exc: Exception | None) -> None:
        if self.idle is not None:
            self.idle.cancel()
        try:
            self.sim.finalize()
        except Exception as failed:  # freeing this session's instances failed: say so, keep serving
            self.serving.say(f"{self.peer}: session ended: {type(failed).__name__}: {failed}")
        finally:
            self.serving.sessions.discard(self)
            self.serving.say(f"connection from {self.peer} closed")
            self.closed.set_result(None)
            if self.serving.once:
                self.serving.stop.set()


class _Door(asyncio.Protocol):
    """A plain connection (Unix socket, socket pair, TCP on loopback without TLS) before its
    session: counted against the serve's bound on connections."""

    def __init__(self, serving: _Serving) -> None:
        self.serving = serving

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        peer = _peer(transport, self.serving.accepted)
        if self.serving.full(peer):
            transport.close()
            return
        session = _Session(self.serving, peer)
        transport.set_protocol(session)
        session.connection_made(transport)

    def connection_lost(self, exc: Exception | None) -> None:
        pass


async def _accept_tls(listener: socket.socket, serving: _Serving, tls: ssl.SSLContext) -> None:
    """Accept TCP connections, each admitted only through a TLS handshake that ends within its
    timeout with a client certificate of the deployment's CA (own accept loop: asyncio's server
    drops a failed handshake without a word; here each refusal is one line naming the peer and
    why)."""
    loop = asyncio.get_running_loop()
    admitting: set[asyncio.Task[None]] = set()
    while True:
        sock, address = await loop.sock_accept(listener)
        peer = "{}:{}".format(*address[:2])
        if serving.full(peer):
            sock.close()
            continue
        task = loop.create_task(_admit(sock, peer, serving, tls))
        admitting.add(task)
        task.add_done_callback(admitting.discard)


async def _admit(sock: socket.socket, peer: str, serving: _Serving, tls: ssl.SSLContext) -> None:
    loop = asyncio.get_running_loop()
    serving.opening += 1
    try:
        await loop.connect_accepted_socket(lambda: _Session(serving, peer, tls=True), sock, ssl=tls,
                                           ssl_handshake_timeout=HANDSHAKE_TIMEOUT_S)
    except (OSError, TimeoutError) as exc:
        why = "no handshake in time" if isinstance(exc, TimeoutError) else handshake_failure(exc)
        serving.say(f"{peer}: refused: TLS: {why}")
        sock.close()
    finally:
        serving.opening -= 1


def _peer(transport: asyncio.BaseTransport, accepted: itertools.count) -> str:
    """HOST:PORT of a TCP peer; of a Unix socket's, its process (the kernel's SO_PEERCRED)."""
    name = transport.get_extra_info("peername")
    if isinstance(name, tuple):
        return "{}:{}".format(*name[:2])
    pid, uid, _ = struct.unpack("iII", transport.get_extra_info("socket").getsockopt(
        socket.SOL_SOCKET, socket.SO_PEERCRED, struct.calcsize("iII")))
    return f"local process {pid} (uid {uid}, connection {next(accepted)})"


@dataclass
class _Serving:
    simulator: Callable[[Log], mosaik_api_v3.Simulator]
    say: Log
    once: bool
    opening: int = 0  # connections in their TLS handshake
    stop: asyncio.Event = field(default_factory=asyncio.Event)
    sessions: set[_Session] = field(default_factory=set)
    accepted: itertools.count = field(default_factory=itertools.count)

    def full(self, peer: str) -> bool:
        """At the bound on connections (handshakes included): then this one is refused, logged."""
        if len(self.sessions) + self.opening < limit("SERVE_CONNECTIONS"):
            return False
        self.say(f"{peer}: refused: already {limit('SERVE_CONNECTIONS')} connections "
                 "(ENCDYN_MAX_SERVE_CONNECTIONS)")
        return True


@dataclass
class _Listening:
    """What a serve accepts connections on: a TCP or Unix server, or (None) the one connection
    it inherited; and its socket file, by path and identity, to remove that and nothing else."""

    shown: str  # for the ready line
    server: asyncio.Server | None = None
    socket_file: tuple[str, int, int] | None = None  # path, st_dev, st_ino
    accepting: asyncio.Task[None] | None = None  # with TLS: the accept loop, on `listener`
    listener: socket.socket | None = None

    def close(self) -> None:
        if self.server is not None:
            self.server.close()
        if self.accepting is not None:
            self.accepting.cancel()

    async def closed(self) -> None:
        if self.server is not None:
            await self.server.wait_closed()
        if self.accepting is not None:
            with contextlib.suppress(asyncio.CancelledError):
                await self.accepting
        if self.listener is not None:
            self.listener.close()
        if self.socket_file is not None:
            path, dev, ino = self.socket_file
            with contextlib.suppress(OSError):
                st = os.lstat(path)
                if (st.st_dev, st.st_ino) == (dev, ino):
                    os.unlink(path)


def _family(host: str) -> socket.AddressFamily:
    return socket.AF_INET6 if ":" in host else socket.AF_INET


def _unix_socket(path: str) -> socket.socket:
    """A socket bound at `path` with mode 0600 from its start (connecting takes write permission:
    its user's alone). The bind fails if anything is at the path, so a serve never takes over
    another's socket, nor a file."""
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        os.fchmod(sock.fileno(), 0o600)  # Linux gives the bound file this mode (no process-wide umask)
        sock.bind(path)
    except OSError:
        sock.close()
        raise
    return sock


async def _listen(at: Address | socket.socket, serving: _Serving, tls: ssl.SSLContext | None) -> _Listening:
    loop = asyncio.get_running_loop()
    factory = functools.partial(_Door, serving)
    if isinstance(at, socket.socket):  # the connection of the run that started this serve
        await loop.connect_accepted_socket(factory, at)
        return _Listening(f"an inherited connection (fd {at.fileno()})")
    try:
        if at.path is None and tls is not None:
            listener = socket.create_server((at.host, at.port), family=_family(at.host))
            listener.setblocking(False)
            accepting = loop.create_task(_accept_tls(listener, serving, tls))
            shown = str(Address(*listener.getsockname()[:2]))
            return _Listening(shown, accepting=accepting, listener=listener)
        if at.path is None:
            server = await loop.create_server(factory, at.host, at.port)
            return _Listening(str(Address(*server.sockets[0].getsockname()[:2])), server)
        sock = _unix_socket(at.path)
        st = os.lstat(at.path)
        server = await loop.create_unix_server(factory, sock=sock)
        return _Listening(str(at), server, (at.path, st.st_dev, st.st_ino))
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE and at.path is not None:
            raise UserError(f"--listen {at}: {at.path} exists (expected a path where nothing is; a serve "
                            "that was killed leaves its socket: remove it)") from None
        raise UserError(f"--listen {at}: cannot listen there: {exc.strerror or exc}") from None


async def serve(at: Address | socket.socket, simulator: Callable[[Log], mosaik_api_v3.Simulator],
                what: str = "", once: bool = False, log: Log | None = None,
                tls: ssl.SSLContext | None = None) -> None:
    """Serve `simulator(log)` per connection until SIGTERM/SIGINT (or, `once`, the first
    connection's end), at an address or on one connected socket (then `once`), over TCP with
    `tls` (a server context that requires a client certificate) if given; the ready line says
    where and `what`."""
    say = log or (lambda text: print(f"encdyn serve: {text}", file=sys.stderr, flush=True))
    serving = _Serving(simulator, say, once or isinstance(at, socket.socket))
    loop = asyncio.get_running_loop()
    listening = await _listen(at, serving, tls)
    try:
        for sig in (signal.SIGTERM, signal.SIGINT):
            loop.add_signal_handler(sig, serving.stop.set)
        print(f"{READY}{listening.shown}" + (f" ({what})" if what else ""), flush=True)
        if isinstance(at, Address) and at.path is None and tls is None:
            say("warning: this channel is unauthenticated plain TCP (--insecure-loopback): every local "
                "user can run these FMUs")
        await serving.stop.wait()
    finally:
        listening.close()
        sessions = list(serving.sessions)
        for session in sessions:
            session.transport.close()
        await asyncio.gather(*(session.closed for session in sessions))
        await listening.closed()
        say("stopped")
