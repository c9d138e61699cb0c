"""When the mosaik master polls instead of sleeping (orchestrator.distributed.spin): while the
simulators it waits for on this host leave it a core, and not after SPIN_BOUND_S of silence."""

from __future__ import annotations

import asyncio

from orchestrator.distributed.spin import SPIN_BOUND_S, Spinner


def test_the_master_spins_only_while_its_simulators_here_leave_it_a_core():
    async def states() -> list[bool]:
        s = Spinner()
        s.cores = 2
        seen = [s.idle()]  # nothing out yet, but just started: spin
        s.sent(here=True)
        seen.append(s.idle())  # one simulator here at work: a core is left
        s.sent(here=True)
        seen.append(s.idle())  # two on two cores: they need this one
        s.sent(here=False)
        seen.append(s.idle())  # one elsewhere takes no core here
        s.answered(here=True)
        seen.append(s.idle())
        s.last -= 2 * SPIN_BOUND_S  # silence longer than the bound (a hung simulator)
        seen.append(s.idle())
        s.answered(here=False)
        seen.append(s.idle())  # an answer: spin again
        return seen

    assert asyncio.run(states()) == [False, False, True, True, False, True, False]

