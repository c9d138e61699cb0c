"""The simulator server behind `encdyn serve`: every mosaik connection gets a fresh simulator
(an FmuSimulator: the FMU instances of one site), so one serve can host several sites of a run,
and runs one after another. SIGTERM (or SIGINT) closes the listening socket and every
connection, which frees their instances, and returns."""

from __future__ import annotations

import asyncio
import ipaddress
import signal
import sys
from collections.abc import Callable

import mosaik_api_v3
from mosaik_api_v3.connection import Channel, Request

from orchestrator.errors import UserError

READY = "encdyn serve: listening on "  # the line a starter waits for, then HOST:PORT


class _Arguments(list):  # type: ignore[type-arg]
    def __repr__(self) -> str:
        return "[...]"


class _Keywords(dict):  # type: ignore[type-arg]
    def __repr__(self) -> str:
        return "{...}"


class QuietChannel(Channel):
    """mosaik_api_v3's request loop formats every request's arguments into a debug line, logging
    on or off: for the evaluator of teleop_split, the repr of 14 ciphertexts, a third of its
    simulator's time per step. The arguments come with a short repr; nothing else changes."""

    async def next_request(self) -> Request:
        request = await super().next_request()
        func, args, kwargs = request.content
        request.content = [func, _Arguments(args), _Keywords(kwargs)]
        return request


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
        channel = QuietChannel(reader, writer, name=peer)
        task = asyncio.current_task()
        assert task is not None
        sessions.add(task)
        try:
            await mosaik_api_v3.run_simulator(channel, sim, api_compliant=True)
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
