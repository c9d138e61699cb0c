"""The simulator server behind `encdyn serve`: every mosaik connection gets a fresh simulator
(an FmuSimulator: the FMU instances of one site), so one serve can host several sites of a run,
and runs one after another. SIGTERM (or SIGINT) closes the listening socket and every
connection, which frees their instances, and returns."""

from __future__ import annotations

import asyncio
import ipaddress
import json
import signal
import sys
import traceback
from collections.abc import Callable

import mosaik_api_v3
from mosaik_api_v3.connection import FAILURE, SUCCESS, encode

from orchestrator.errors import UserError

READY = "encdyn serve: listening on "  # the line a starter waits for, then HOST:PORT


MAX_FRAME_BYTES = 256 << 20  # a request or an answer: far above a site's largest (its init, some kB)


async def answer(reader: asyncio.StreamReader, writer: asyncio.StreamWriter,
                 sim: mosaik_api_v3.Simulator) -> None:
    """The simulator's side of mosaik's protocol, as mosaik-api-v3 documents it: each request a
    length-prefixed JSON [0, id, [method, args, kwargs]], answered in turn with [1, id, result]
    or [2, id, [type, message, traceback...]], until "stop" or the end of the stream; then the
    simulator's finalize. (mosaik-api-v3's own loop queues each request through a second task and
    formats its arguments into a debug line it does not print: a fifth of a round trip.) The
    simulator never calls back into mosaik, which is all this leaves out."""
    methods = {name: getattr(sim, name) for name in ("init", "create", "setup_done", "step", "get_data",
                                                     *sim.meta.get("extra_methods", []))}
    try:
        while True:
            try:
                size = int.from_bytes(await reader.readexactly(4), "big")
                if size > MAX_FRAME_BYTES:
                    raise ValueError(f"a request of {size} bytes (at most {MAX_FRAME_BYTES})")
                _, msg_id, (method, args, kwargs) = json.loads(await reader.readexactly(size))
            except asyncio.IncompleteReadError:
                return
            if method == "stop":
                return
            try:
                if method == "init":
                    sim.time_resolution = kwargs["time_resolution"]
                out = encode([SUCCESS, msg_id, methods[method](*args, **kwargs)])
            except Exception as exc:  # the simulator's failure travels to the master, as mosaik's does
                why = [type(exc).__name__, str(exc), *traceback.format_exception(exc)]
                out = encode([FAILURE, msg_id, why])
            writer.write(out)
            await writer.drain()
    finally:
        sim.finalize()


def parse_address(text: str, where: str) -> tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 <= int(port) <= 65535:
        raise UserError(f"{where}: expected HOST:PORT (a port 0..65535), got '{text}'")
    return host, int(port)


def is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


Log = Callable[[str], None]


async def serve(host: str, port: int, simulator: Callable[[Log], mosaik_api_v3.Simulator], what: str = "",
                once: bool = False, log: Log | None = None) -> None:
    """Serve `simulator(log)` per connection until SIGTERM/SIGINT (or, `once`, the first
    connection's end); the ready line says where and `what`."""
    say = log or (lambda text: print(f"encdyn serve: {text}", file=sys.stderr, flush=True))
    stop = asyncio.Event()
    sessions: set[asyncio.Task[None]] = set()

    async def session(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        peer = "{}:{}".format(*writer.get_extra_info("peername")[:2])
        say(f"connection from {peer}")
        sim = simulator(lambda text: say(f"{peer}: {text}"))
        task = asyncio.current_task()
        assert task is not None
        sessions.add(task)
        try:
            await answer(reader, writer, sim)
        except Exception as exc:  # a broken connection ends this session, never the serve
            say(f"{peer}: session ended: {type(exc).__name__}: {exc}")
        finally:
            sessions.discard(task)
            writer.close()
            say(f"connection from {peer} closed")
            if once:
                stop.set()

    try:
        server = await asyncio.start_server(session, host, port)
    except OSError as exc:
        raise UserError(f"--listen {host}:{port}: cannot listen there: {exc.strerror or exc}") from None
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(sig, stop.set)
    bound = "{}:{}".format(*server.sockets[0].getsockname()[:2])
    print(f"{READY}{bound}" + (f" ({what})" if what else ""), flush=True)
    if not is_loopback(host):
        say("warning: mosaik's channel is unauthenticated plain TCP: anyone who reaches this port "
            "can run these FMUs; listen only on loopback or a private network")
    try:
        await stop.wait()
    finally:
        server.close()
        for task in list(sessions):
            task.cancel()
        await asyncio.gather(*sessions, return_exceptions=True)
        await server.wait_closed()
        say("stopped")
