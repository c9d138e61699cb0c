"""Numbers a user gives, turned into floats the run can use, or a UserError naming them: the one
place where an integer beyond the float range, a time grid finer than the float spacing of its
times and a computation on user numbers that overflows become a named error, not a traceback
(OverflowError, scipy's "t_eval not properly sorted", "math domain error")."""

from __future__ import annotations

import math
import threading
from collections.abc import Iterator
from contextlib import contextmanager

from encdyn import limits
from encdyn.errors import UserError, quoted

# Communication times t_k = start + k step are computed in floats: the step must be this many
# times the float spacing at the largest |t|, so that every t_k is distinct and within a
# thousandth of a step of its exact value.
STEP_SPACINGS = 1024


def finite(value: object, what: str) -> float:
    """A JSON/TOML number as a finite float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise UserError(f"{what}: expected a number, got {quoted(value)}")
    try:
        x = float(value)
    except OverflowError:  # an int: JSON and TOML have integers of any size
        digits = int(value.bit_length() * math.log10(2)) + 1  # str() refuses past 4300 digits
        raise UserError(f"{what}: an integer of about {digits} digits is beyond the range of a float "
                        f"(expected a finite number, at most {_MAX:.4g})") from None
    if not math.isfinite(x):
        raise UserError(f"{what}: expected a finite number, got {x}")
    return x


_MAX = 1.7976931348623157e308


def steps(start: float, stop: float, step: float, what: str) -> int:
    """The number of communication steps of start .. stop by step (finite floats), or a UserError
    naming `what` (the file and field): a stop before the start, a step longer than the run or one
    that does not divide it, more steps than the limit, a step below the float spacing of the times."""
    if stop <= start:
        raise UserError(f"{what}.stop: expected a stop time > start ({start}), got {stop}")
    span = stop - start
    if not math.isfinite(span):
        raise UserError(f"{what}: stop - start = {stop:g} - {start:g} is beyond the range of a float "
                        "(expected a run of finite length)")
    if step <= 0:
        raise UserError(f"{what}.step: expected a step > 0, got {step:g}")
    if step > span:
        raise UserError(f"{what}.step: step {step:.6g} is longer than the run (stop - start = {span:.6g}): "
                        "expected a step that divides it")
    n = span / step
    limits.at_most("STEPS", n, f"{what}: communication steps (stop - start)/step")
    far = max(abs(start), abs(stop))
    spacing = math.ulp(far)
    if step < STEP_SPACINGS * spacing:
        raise UserError(f"{what}.step: step {step:.6g} is below the resolution of the times it steps "
                        f"(floats near t = {far:.6g} are {spacing:.3g} apart): expected a step of at "
                        f"least {STEP_SPACINGS * spacing:.3g}, or times nearer 0")
    if abs(n - round(n)) > 1e-9 * max(1.0, n):
        raise UserError(f"{what}.step: expected a step that divides stop - start, got {step}")
    return round(n)


def seconds(value: object, what: str) -> float:
    """A positive duration that a wait of this process can take (threading.TIMEOUT_MAX: a longer
    one overflows the system's timer, an OverflowError in the middle of a sweep)."""
    x = finite(value, what)
    if x <= 0:
        raise UserError(f"{what}: expected a number > 0, got {value}")
    if x > threading.TIMEOUT_MAX:
        raise UserError(f"{what}: expected at most {threading.TIMEOUT_MAX:.4g} seconds (the longest wait the "
                        f"system's timers take), got {x:g}")
    return x


@contextmanager
def computed(what: str) -> Iterator[None]:
    """A computation on a user's numbers (a reference model at the graph's times and parameters):
    an overflow or a value outside a function's domain there is a UserError naming `what`."""
    import numpy as np

    try:
        with np.errstate(over="raise", divide="raise", invalid="raise"):  # numpy's warnings too
            yield
    except (ArithmeticError, ValueError) as exc:
        raise UserError(f"{what}: cannot be computed with these numbers: {str(exc)[:200]} (expected "
                        "parameters and times whose values stay within the float range)") from None
