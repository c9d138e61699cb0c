"""The master's event loop kept busy while it waits for its simulators' answers.

On a machine whose idle CPUs wake slowly (a virtual machine's vCPU halts, and waking it takes
an inter-processor interrupt through the hypervisor), a run whose loop sleeps between answers
pays that wake-up on every one, and the simulator's send pays for waking it. Polling instead
keeps the run's CPU awake, so an answer is read as it lands (benchmarks/bench_distributed.py).
It costs one busy core while stepping, as the local engine's master uses one. While the
simulators this host is waiting for are as many as its CPUs, they need the master's CPU too:
the loop then gives it up at every turn (sched_yield), which lets a woken simulator run at
once and still never halts the CPU. After SPIN_BOUND_S without any request or answer (a slow
FMU, a hung simulator) the loop sleeps until the next."""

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
        """Nothing sent or answered for SPIN_BOUND_S: sleep."""
        return self.loop.time() - self.last > SPIN_BOUND_S

    def crowded(self) -> bool:
        """The simulators at work here need every CPU, this one's too."""
        return self.working_here >= self.cores

    async def run(self) -> None:
        """Until cancelled: yield to the loop at once (it polls its sockets without waiting),
        giving up the CPU first while crowded, or sleep until the next request or answer."""
        while True:
            if self.idle():
                self.activity.clear()
                await self.activity.wait()
            elif self.crowded():
                os.sched_yield()
            await asyncio.sleep(0)
