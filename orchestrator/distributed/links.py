"""The master's connection to one site's simulator: a mosaik Starter that connects to a
running `encdyn serve`, and a proxy that bounds every call by a timeout, counts the bytes of the
stream both ways, and turns every way a simulator can fail (unreachable, connection lost,
no answer in time, an FMU error) into one LinkFault naming the component (or the site, when the
fault is not one component's) and its address."""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import json
import ssl
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, cast

from mosaik.exceptions import SimulationError
from mosaik.proxies import BaseProxy, extract_version
from mosaik.starters import Starter
from mosaik_api_v3.connection import FAILURE, REQUEST, RemoteException, encode

from encdyn.distributed.address import Address
from encdyn.distributed.fmusim import STEP_NS
from encdyn.distributed.frames import Frames
from encdyn.distributed.placement import Site
from encdyn.distributed.spin import Spinner
from encdyn.distributed.tls import handshake_failure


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
    sample: dict[str, Any] | None = None  # and its outputs there (encdyn.termination.final_row)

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
    at: Address
    timeout: float  # seconds, for connecting and for each call
    start: float  # experiment start and step: the time of a failing step
    step: float
    faults: list[Fault]  # shared by the links of a run: the first one is why the run stopped
    sent: int = 0
    received: int = 0
    steps: int = 0
    proxy: _TimedProxy | None = None
    answered: Callable[[int, dict[str, dict[str, Any]]], None] | None = None  # (point, its step's outputs)
    spinner: Spinner | None = None
    tls: ssl.SSLContext | None = None  # over TCP: mutual TLS (encdyn.distributed.tls)
    plain: dict[str, Any] | None = None  # an ordinary mosaik simulator: its entity "eid", what it "reads"
    here: bool = field(init=False)  # the simulator shares this host's cores

    @property
    def address(self) -> str:
        return str(self.at)

    def __post_init__(self) -> None:
        self.here = self.at.here

    @property
    def channel(self) -> str:
        """How the channel is protected (summary.json, the run's log)."""
        if self.at.pair is not None:
            return "socket pair"
        if not self.at.tcp:
            return "unix socket"
        if self.plain is not None:
            return "plain TCP, unauthenticated (an ordinary mosaik simulator)"
        return "mutual TLS 1.3" if self.tls is not None else "plain TCP, unauthenticated"

    def now(self) -> float:
        return self.start + self.steps * self.step

    def fail(self, function: str, reason: str, t: float | None = None, log: list[str] | None = None,
             ended: bool = False, reached: float | None = None, component: str | None = None,
             sample: dict[str, Any] | None = None) -> LinkFault:
        """The fault of `component`, or of the simulator (then: of its component, if it has one)."""
        when = self.now() if t is None else t
        members = self.site.members
        who = component if component is not None else (members[0] if len(members) == 1 else None)
        fault = Fault(who, self.site.name, self.address, function, reason, when, log or [], ended, reached,
                      sample)
        self.faults.append(fault)
        return LinkFault(fault)

    async def call(self, method: str, *args: Any) -> Any:
        """An extra method of the simulator (initialization, termination)."""
        assert self.proxy is not None
        return await self.proxy.send([method, list(args), {}])


class _Stream(asyncio.Protocol):
    """The run's end of one connection: each answer frame resolves the request waiting
    for it, in the callback that completes the frame (no reader task to wake)."""

    def __init__(self, link: Link) -> None:
        self.link = link
        self.frames = Frames("an answer")
        self.waiting: asyncio.Future[Any] | None = None
        self.lost: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        self.broken: Exception | None = None  # why this connection cannot carry another request
        self.answers = 0

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        self.transport = cast(asyncio.Transport, transport)  # uvloop's is not a subclass

    def data_received(self, data: bytes) -> None:
        self.link.received += len(data)
        try:
            answers = self.frames.feed(data)
        except ValueError as exc:
            self.cut(exc)
            return
        for answer in answers:
            if self.waiting is None or self.waiting.done():
                self.cut(ValueError("an answer to no request"))
                return
            self.answers += 1
            self.waiting.set_result(answer)

    def cut(self, why: Exception) -> None:
        self.broken = why
        if self.waiting is not None and not self.waiting.done():
            self.waiting.set_exception(why)
        self.transport.close()

    def connection_lost(self, exc: Exception | None) -> None:
        if self.broken is None:
            self.cut(ConnectionResetError("the connection is closed"))
        self.lost.set_result(None)


class _TimedProxy(BaseProxy):
    """mosaik's side of one site's simulator: each request written and its answer awaited in
    turn, one at a time (mosaik and this run never have two requests at one simulator), in
    mosaik's frames (mosaik_api_v3.connection.encode), bounded by the link's timeout, counted both
    ways; every way it can fail is a LinkFault. (mosaik's RemoteProxy and Channel pass each answer
    through a reader task and a future, and serve callbacks from the simulator, which EncDyn's
    never makes.)"""

    def __init__(self, stream: _Stream, link: Link) -> None:
        super().__init__()
        self.stream, self.link = stream, link
        self._ids = itertools.count()
        self.stopped = False
        self.stepped: dict[str, dict[str, Any]] | None = None  # the outputs the last step answered with

    async def init(self, sid: str, **kwargs: Any) -> list[int]:
        self._meta = await self.send(["init", [sid], kwargs])
        return extract_version(self._meta)

    @property
    def meta(self) -> Any:
        return self._meta

    async def stop(self) -> None:
        """End the session ("stop" needs no answer) and close, also when the peer is gone or hangs."""
        if self.stopped:
            return
        self.stopped = True
        transport = self.stream.transport
        if not transport.is_closing():
            transport.write(encode([REQUEST, next(self._ids), ["stop", [], {}]]))
        transport.close()
        with contextlib.suppress(TimeoutError):
            await asyncio.wait_for(asyncio.shield(self.stream.lost), 1.0)

    async def send(self, request: Any) -> Any:
        method = request[0]
        if method == "get_data":  # mosaik asks only after a step: from that step's answer
            assert self.stepped is not None
            return {eid: {a: self.stepped[eid][a] for a in attrs} for eid, attrs in request[1][0].items()}
        if method != "step":
            return await self._call(request, method)
        self.link.steps = int(request[1][0])
        self.stepped = None
        if self.link.plain is not None:
            return await self._plain_step(request)
        answer = await self._call(request, "fmi2DoStep")
        if not (isinstance(answer, list) and len(answer) == 2 and isinstance(answer[1], dict)):
            raise self.link.fail("fmi2DoStep", f"answered a step without its outputs, {str(answer)[:40]!r} "
                                 "(expected an encdyn serve there)")
        answer, self.stepped = answer  # [next time, its outputs] (fmusim.OUTPUTS_WITH_STEP)
        timed = (isinstance(out, dict) and isinstance(out.get(STEP_NS), int) for out in self.stepped.values())
        if not all(timed):
            raise self.link.fail("fmi2DoStep", "answered a step without each component's doStep time "
                                 "(expected an encdyn serve of this version there)")
        if self.link.answered is not None:
            self.link.answered(self.link.steps, self.stepped)
        return answer

    async def _plain_step(self, request: Any) -> Any:
        """An ordinary mosaik simulator's step (mosaik's protocol): the step, which must ask for
        the next macro step, then get_data of every output the run reads, in place of the outputs
        an encdyn serve sends with the step."""
        link, plain, k = self.link, self.link.plain, self.link.steps
        assert plain is not None
        answer = await self._call(request, "step")
        if answer != k + 1:
            raise link.fail("step", f"asked to step next at {str(answer)[:40]}, not {k + 1} (an ordinary "
                            "mosaik simulator here steps every macro step: a step size of 1)")
        data = await self._call(["get_data", [{plain["eid"]: plain["reads"]}], {}], "get_data")
        values = data.get(plain["eid"]) if isinstance(data, dict) else None
        reads = plain["reads"]
        if not (isinstance(values, dict) and all(isinstance(values.get(a), int | float) for a in reads)):
            raise link.fail("get_data", f"answered {str(data)[:60]!r} (expected a number for each of "
                            f"{', '.join(plain['reads'])})")
        self.stepped = {plain["eid"]: values}
        if link.answered is not None:
            link.answered(k, {link.site.members[0]: {a: float(values[a]) for a in plain["reads"]}})
        return answer

    async def _call(self, request: Any, function: str) -> Any:
        link = self.link
        try:
            return await self._exchange(request)
        except TimeoutError:
            self.stream.cut(TimeoutError())  # a late answer must not pass for the next one's
            raise link.fail(function, f"got no answer within {link.timeout:g} s (call timeout; the "
                            "simulator hangs or is stopped)") from None
        except OSError:
            # under TLS 1.3 a serve that refuses the run's certificate does so after the handshake
            if link.tls is not None and self.stream.answers == 0:
                raise link.fail(function, "lost the connection before any answer (the serve may have refused "
                                "this run's certificate: its log says why)") from None
            raise link.fail(function, "lost the connection (the simulator process died or closed it)") \
                from None
        except ValueError as exc:  # a frame that is not mosaik's, or not this request's answer
            raise link.fail(function, f"broke mosaik's protocol: {exc}") from None
        except RemoteException as exc:
            raise _remote_fault(link, function, exc) from None

    async def _exchange(self, request: Any) -> Any:
        stream = self.stream
        if stream.broken is not None:
            raise stream.broken
        if self.stopped:
            raise ConnectionResetError("the connection is closed")
        assert stream.waiting is None, "two requests at once on one simulator"
        msg_id = next(self._ids)
        frame = encode([REQUEST, msg_id, request])
        loop = asyncio.get_running_loop()
        stream.waiting = answer = loop.create_future()
        # one timer per call, not an asyncio.timeout scope: a tenth of the run's own time per step
        timer = loop.call_later(self.link.timeout, _expire, answer)
        spinner, here = self.link.spinner, self.link.here
        if spinner is not None:
            spinner.sent(here)  # before anything that can fail: `answered` below always follows
        try:
            stream.transport.write(frame)
            self.link.sent += len(frame)
            message = await answer
        finally:
            timer.cancel()
            stream.waiting = None
            if spinner is not None:
                spinner.answered(here)
        if not (isinstance(message, list) and len(message) == 3):
            raise ValueError(f"an answer that is not [kind, id, content]: {str(message)[:40]!r}")
        kind, answer_id, content = message
        if answer_id != msg_id:
            raise ValueError(f"an answer to request {answer_id}, expected {msg_id}")
        if kind == FAILURE:
            raise RemoteException(*content)
        return content


def _expire(answer: asyncio.Future[Any]) -> None:
    if not answer.done():
        answer.set_exception(TimeoutError())


def _remote_fault(link: Link, function: str, exc: RemoteException) -> LinkFault:
    try:  # a failure of encdyn.distributed.fmusim: JSON with the FMU's own account
        info = json.loads(exc.remote_msg)
        sample = info.get("sample")
        return link.fail(info["function"], info["reason"], float(info["time"]), list(info["log"]),
                         bool(info["ended"]), info["reached"], info["component"],
                         dict(sample) if isinstance(sample, dict) else None)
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
            _, stream = await asyncio.wait_for(link.at.connect(lambda: _Stream(link), link.tls), link.timeout)
        except ssl.SSLError as exc:
            raise link.fail("connect", f"TLS: {handshake_failure(exc)} (expected a serve with a certificate "
                            f"of this run's CA for {link.at.host})") from None
        except (OSError, TimeoutError) as exc:
            why = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc) or repr(exc))
            raise link.fail("connect", f"cannot reach the simulator: {why} (is `encdyn serve` running "
                            "there?)") from None
        link.proxy = _TimedProxy(stream, link)
        return link.proxy

    @classmethod
    def from_starter_config(cls, starter_config: Any) -> Starter | None:
        return None
