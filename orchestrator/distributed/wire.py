"""A ciphertext between two sites: one mosaik value, the base64 text of its limbs (fmi2Integer,
32-bit little-endian), so that JSON carries one short string, not a list of numbers (decoding
and encoding those lists was a fifth of a simulator's time per step)."""

from __future__ import annotations

import binascii
import sys
from array import array

LIMB_BYTES = 4


def text_of(raw: bytes | memoryview) -> str:
    """The wire text of limbs in this host's byte order."""
    if sys.byteorder == "big":
        raw = _swapped(raw)
    return binascii.b2a_base64(raw, newline=False).decode("ascii")


def limbs_of(text: object, n: int, what: str) -> bytes:
    """The n limbs of a wire text, in this host's byte order; ValueError naming `what` otherwise."""
    try:
        raw = binascii.a2b_base64(text, strict_mode=True) if isinstance(text, str) else b""
    except (binascii.Error, ValueError):  # not base64, or not ASCII
        raw = b""
    if len(raw) != n * LIMB_BYTES:
        raise ValueError(f"{what}: expected the base64 text of {n} limbs ({n * LIMB_BYTES} bytes), "
                         f"got {str(text)[:40]!r}")
    if sys.byteorder == "big":
        raw = _swapped(raw)
    return raw


def _swapped(raw: bytes | memoryview) -> bytes:
    """32-bit limbs in the other byte order (from bytes, not from a sequence of numbers)."""
    limbs = array("i")
    limbs.frombytes(raw)
    limbs.byteswap()
    return limbs.tobytes()
