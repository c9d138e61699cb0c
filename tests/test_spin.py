"""When the mosaik master polls instead of sleeping (encdyn.distributed.spin): always while
it steps, giving up its CPU at every turn while the simulators it waits for on this host need
every CPU, and not after SPIN_BOUND_S of silence."""

from __future__ import annotations

import asyncio

from encdyn.distributed.spin import SPIN_BOUND_S, Spinner


def test_the_master_gives_up_its_cpu_while_its_simulators_here_need_every_one():
    async def states() -> list[tuple[bool, bool]]:
        s = Spinner()
        s.cores = 2
        seen = [(s.idle(), s.crowded())]  # just started: spin
        s.sent(here=True)
        seen.append((s.idle(), s.crowded()))  # one simulator here at work: a CPU is left
        s.sent(here=True)
        seen.append((s.idle(), s.crowded()))  # two on two CPUs: they need this one too
        s.sent(here=False)
        seen.append((s.idle(), s.crowded()))  # one elsewhere takes no CPU here
        s.answered(here=True)
        seen.append((s.idle(), s.crowded()))
        s.last -= 2 * SPIN_BOUND_S  # silence longer than the bound (a hung simulator)
        seen.append((s.idle(), s.crowded()))
        s.answered(here=False)
        seen.append((s.idle(), s.crowded()))  # an answer: spin again
        return seen

    assert asyncio.run(states()) == [(False, False), (False, False), (False, True), (False, True),
                                     (False, False), (True, False), (False, False)]
