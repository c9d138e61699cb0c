"""The master's connection to one site's simulator: a mosaik Starter that connects to a
running `encdyn serve`, and a proxy that bounds every call by a timeout, counts the bytes of the
TCP stream both ways, and turns every way a simulator can fail (unreachable, connection lost,
no answer in time, an FMU error) into one LinkFault naming the component (or the site, when the
fault is not one component's) and its address."""

from __future__ import annotations

import asyncio
import contextlib
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from mosaik.exceptions import ConnectionClosedError, SimulationError
from mosaik.proxies import BaseProxy, RemoteProxy
from mosaik.starters import Starter
from mosaik_api_v3.connection import Channel, RemoteException

from orchestrator.distributed.placement import Site


@dataclass
class Fault:
    """Where and why a run stopped: in which component, or (None) in the simulator of a site of
    several, and which site."""

    component: str | None
    site: str
    address: str
    function: str
    reason: str
    time: float
    log: list[str] = field(default_factory=list)
    ended: bool = False  # not a fault: the component ended the simulation (fmi2Terminated)
    reached: float | None = None  # then: its last successful time, if it said

    def describe(self) -> dict[str, Any]:
        return {"component": self.component, "site": self.site, "address": self.address,
                "function": self.function, "time": self.time, "reason": self.reason}


class LinkFault(SimulationError):
    """Raised through mosaik's scheduler so that the run stops at the first fault."""

    def __init__(self, fault: Fault) -> None:
        who = fault.component or fault.site
        super().__init__(f"{who} at {fault.address}: {fault.function} {fault.reason}")
        self.fault = fault


@dataclass
class Link:
    site: Site
    host: str
    port: int
    timeout: float  # seconds, for connecting and for each call
    start: float  # experiment start and step: the time of a failing step
    step: float
    faults: list[Fault]  # shared by the links of a run: the first one is why the run stopped
    sent: int = 0
    received: int = 0
    steps: int = 0
    closed: bool = False  # the peer closed the stream: a request sent now would get no answer
    proxy: _TimedProxy | None = None
    answered: Callable[[int, dict[str, dict[str, Any]]], None] | None = None  # (point, its step's outputs)

    @property
    def address(self) -> str:
        return f"{self.host}:{self.port}"

    def now(self) -> float:
        return self.start + self.steps * self.step

    def fail(self, function: str, reason: str, t: float | None = None, log: list[str] | None = None,
             ended: bool = False, reached: float | None = None, component: str | None = None) -> LinkFault:
        """The fault of `component`, or of the simulator (then: of its component, if it has one)."""
        when = self.now() if t is None else t
        members = self.site.members
        who = component if component is not None else (members[0] if len(members) == 1 else None)
        fault = Fault(who, self.site.name, self.address, function, reason, when, log or [], ended, reached)
        self.faults.append(fault)
        return LinkFault(fault)

    async def call(self, method: str, *args: Any) -> Any:
        """An extra method of the simulator (initialization, termination)."""
        assert self.proxy is not None
        return await self.proxy.send([method, list(args), {}])


class _CountingReader:
    """The reading end of the stream as mosaik's Channel uses it, counting bytes. A reset
    connection (a killed peer) reads as the end of the stream, which the Channel handles (a
    ConnectionResetError would end its reader silently, leaving every call to time out)."""

    def __init__(self, reader: asyncio.StreamReader, link: Link) -> None:
        self._reader, self._link = reader, link

    async def readexactly(self, n: int) -> bytes:
        try:
            data = await self._reader.readexactly(n)
        except (asyncio.IncompleteReadError, OSError) as exc:
            self._link.closed = True
            raise asyncio.IncompleteReadError(b"", n) from exc
        self._link.received += len(data)
        return data


class _CountingWriter:
    def __init__(self, writer: asyncio.StreamWriter, link: Link) -> None:
        self._writer, self._link = writer, link

    def write(self, data: bytes) -> None:
        if self._writer.transport.is_closing():  # uvloop raises RuntimeError writing to it
            raise ConnectionResetError("the connection is closed")
        self._link.sent += len(data)
        self._writer.write(data)

    async def drain(self) -> None:
        await self._writer.drain()

    def close(self) -> None:
        self._writer.close()

    async def wait_closed(self) -> None:
        try:
            await self._writer.wait_closed()
        except OSError:  # the peer is gone already: the connection is closed either way
            pass


class _TimedProxy(RemoteProxy):
    def __init__(self, channel: Channel, mosaik_remote: Any, link: Link) -> None:
        super().__init__(channel, mosaik_remote)
        self.link = link
        self.stopped = False
        self.stepped: dict[str, dict[str, Any]] | None = None  # the outputs the last step answered with

    async def stop(self) -> None:
        """mosaik's RemoteProxy.stop, also when the peer is gone (a reset connection) or hangs
        (then its request reader would wait for an end of requests that never comes)."""
        if self.stopped:
            return
        self.stopped = True
        with contextlib.suppress(TimeoutError, asyncio.IncompleteReadError, ConnectionError):
            await asyncio.wait_for(self._channel.send(["stop", [], {}]), 0.1)  # no answer comes
        await self._channel.close()
        self._reader_task.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await self._reader_task

    async def send(self, request: Any) -> Any:
        method = request[0]
        if method == "get_data" and self.stepped is not None:  # after a step: from its answer
            return {eid: {a: self.stepped[eid][a] for a in attrs} for eid, attrs in request[1][0].items()}
        if method != "step":
            return await self._call(request, method)
        self.link.steps = int(request[1][0])
        self.stepped = None
        answer = await self._call(request, "fmi2DoStep")
        if not (isinstance(answer, list) and len(answer) == 2 and isinstance(answer[1], dict)):
            raise self.link.fail("fmi2DoStep", f"answered a step without its outputs, {str(answer)[:40]!r} "
                                 "(expected an encdyn serve there)")
        answer, self.stepped = answer  # [next time, its outputs] (fmusim.OUTPUTS_WITH_STEP)
        if self.link.answered is not None:
            self.link.answered(self.link.steps, self.stepped)
        return answer

    async def _call(self, request: Any, function: str) -> Any:
        link = self.link
        try:
            if link.closed:
                raise ConnectionResetError
            async with asyncio.timeout(link.timeout):
                return await super().send(request)
        except TimeoutError:
            raise link.fail(function, f"got no answer within {link.timeout:g} s (call timeout; the "
                            "simulator hangs or is stopped)") from None
        except (ConnectionClosedError, ConnectionError, asyncio.IncompleteReadError):
            raise link.fail(function, "lost the connection (the simulator process died or closed it)") \
                from None
        except RemoteException as exc:
            raise _remote_fault(link, function, exc) from None


def _remote_fault(link: Link, function: str, exc: RemoteException) -> LinkFault:
    try:  # a failure of orchestrator.distributed.fmusim: JSON with the FMU's own account
        info = json.loads(exc.remote_msg)
        return link.fail(info["function"], info["reason"], float(info["time"]), list(info["log"]),
                         bool(info["ended"]), info["reached"], info["component"])
    except (ValueError, KeyError, TypeError):
        return link.fail(function, f"failed in the simulator: {exc.remote_type}: {exc.remote_msg}")


class LinkStarter(Starter):
    """mosaik's ConnectStarter, with the timeout, the counting and the faults of a Link."""

    def __init__(self, link: Link) -> None:
        self.link = link
        self.api_version = None

    async def start(self, sim_id: str, mosaik_remote: Any, mosaik_config: Any) -> BaseProxy:
        link = self.link
        try:
            opening = asyncio.open_connection(link.host, link.port)
            reader, writer = await asyncio.wait_for(opening, link.timeout)
        except (OSError, TimeoutError) as exc:
            why = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
            raise link.fail("connect", f"cannot reach the simulator: {why} (is `encdyn serve` running "
                            "there?)") from None
        channel = Channel(_CountingReader(reader, link), _CountingWriter(writer, link),  # type: ignore[arg-type]
                          name=sim_id)
        link.proxy = _TimedProxy(channel, mosaik_remote, link)
        return link.proxy

    @classmethod
    def from_starter_config(cls, starter_config: Any) -> Starter | None:
        return None
