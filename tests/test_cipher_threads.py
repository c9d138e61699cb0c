"""Contexts are independent: two in one process, interleaved, and two in two Python threads
reproduce a single context's seeded computation exactly."""

from __future__ import annotations

import threading

from encdyn.cipher import Context

STEPS = 40


def _context() -> Context:
    return Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=61)


def _step(ctx: Context, state: dict) -> None:
    """One step of a small encrypted recurrence, x <- 0.9 x - x^2 (scale 2), with fresh noise."""
    x = ctx.encrypt(state["x"], 1)
    nxt = x * ctx.encrypt(0.9, 1) - x * x
    state["x"], verdict = nxt.decrypt_verdict()
    state["limbs"].append(nxt.limbs.tobytes())
    state["verdicts"].append(verdict)


def _run(ctx: Context) -> dict:
    state = {"x": 0.5, "limbs": [], "verdicts": []}
    for _ in range(STEPS):
        _step(ctx, state)
    return state


def test_two_contexts_interleaved_in_one_process(built_lib_dir):
    with _context() as solo:
        reference = _run(solo)
    with _context() as a, _context() as b:
        sa = {"x": 0.5, "limbs": [], "verdicts": []}
        sb = {"x": 0.5, "limbs": [], "verdicts": []}
        for _ in range(STEPS // 2):
            _step(a, sa)
            _step(b, sb)
            _step(b, sb)  # b runs ahead, so a shared noise stream would show
            _step(a, sa)
    assert sa == sb == reference
    assert len(reference["limbs"]) == STEPS and reference["x"] != 0.5


def test_two_contexts_in_two_threads(built_lib_dir):
    with _context() as solo:
        reference = _run(solo)
    results: list[dict] = [{}, {}]
    errors: list[BaseException] = []

    def worker(i: int) -> None:
        try:
            with _context() as ctx:
                results[i] = _run(ctx)
        except BaseException as exc:
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert results[0] == results[1] == reference
