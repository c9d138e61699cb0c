"""A signal that arrives while an FMU is inside one of its calls runs its Python handler in the
first Python code that runs next, which can be the FMU's logger callback: the KeyboardInterrupt
(Ctrl-C, or SIGTERM as encdyn.cli raises it) was raised there, and ctypes prints and drops an
exception raised in a callback, so the run went on and wrote its results. The logger keeps it;
the master raises it once the FMU's call has returned."""

from __future__ import annotations

import ctypes
from collections import deque

import pytest
from fmpy.fmi2 import fmi2CallbackLoggerTYPE

from encdyn import fmucache


class _Interrupted(deque):
    """A log sink that takes a signal the moment the FMU logs (as a handler running there does)."""

    def append(self, line: str) -> None:
        raise KeyboardInterrupt


def _log_from_c(key: int, message: bytes) -> None:
    """Call the logger through its C function pointer, as an FMU does (not as a Python call)."""
    address = ctypes.cast(fmucache._LOGGER, ctypes.c_void_p).value
    fmi2CallbackLoggerTYPE(address)(ctypes.c_void_p(key), b"inst", 3, b"logStatusError", message)


def test_an_interrupt_taken_in_the_logger_is_raised_after_the_call(capfd):
    key = 987_654
    fmucache._sinks[key] = _Interrupted()
    try:
        _log_from_c(key, b"keyFile: cannot open")  # returns normally: the FMU's call goes on
        assert "Exception ignored" not in capfd.readouterr().err  # nothing dropped by ctypes
        with pytest.raises(KeyboardInterrupt):
            fmucache.raise_interrupt()
        fmucache.raise_interrupt()  # raised once: nothing left
    finally:
        fmucache._sinks.pop(key, None)


def test_the_logger_still_records_lines_when_no_signal_comes():
    key = 987_655
    fmucache._sinks[key] = deque()
    try:
        _log_from_c(key, b"hello")
        assert list(fmucache._sinks[key]) == ["[Error] logStatusError: hello"]
        fmucache.raise_interrupt()  # no interrupt: returns
    finally:
        fmucache._sinks.pop(key, None)
