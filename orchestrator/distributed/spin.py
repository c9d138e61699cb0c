"""The master's event loop kept busy while it waits for its simulators' answers.

On a machine whose idle CPUs wake slowly (a virtual machine's vCPU halts, and waking it takes
an inter-processor interrupt through the hypervisor), a run whose loop sleeps between answers
pays that wake-up on every one, and the simulator's send pays for waking it. Polling instead
keeps the run's CPU awake, so an answer is read as it lands (benchmarks/bench_distributed.py).
It costs one busy core while stepping, as the local engine's master uses one, and only when
the simulators this host is waiting for still have a core each besides: with more of them at
work than that, they need the master's core, and the loop sleeps. After SPIN_BOUND_S without
any request or answer (a slow FMU, a hung simulator) it sleeps until the next."""

from __future__ import annotations

import asyncio
import os

SPIN_BOUND_S = 0.01


class Spinner:
    def __init__(self) -> None:
        self.loop = asyncio.get_running_loop()
        self.last = self.loop.time()
        self.activity = asyncio.Event()
        self.cores = len(os.sched_getaffinity(0))
        self.working_here = 0  # requests out to simulators on this host, not yet answered

    def sent(self, here: bool) -> None:
        self.working_here += here
        self._touch()

    def answered(self, here: bool) -> None:
        self.working_here -= here
        self._touch()

    def _touch(self) -> None:
        self.last = self.loop.time()
        self.activity.set()

    def idle(self) -> bool:
        return self.working_here >= self.cores or self.loop.time() - self.last > SPIN_BOUND_S

    async def run(self) -> None:
        """Until cancelled: yield to the loop at once (it polls its sockets without waiting), or
        sleep until the next request or answer while spinning would not pay."""
        while True:
            if self.idle():
                self.activity.clear()
                await self.activity.wait()
            await asyncio.sleep(0)
