"""cipher.h's ciphertext layout, decoded in Python: 4 header limbs, V value limbs, then the
shadow (a signed limb count and |m|)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

MAGIC = 0x4544
HEADER = 4
FLAG_SHADOW = 0x01
FLAG_SATURATED = 0x02
FLAG_NEGATIVE = 0x04


def to_int(limbs: Sequence[int]) -> int:
    """Unsigned little-endian value of 32-bit limbs stored as int32."""
    return sum((int(x) & 0xFFFFFFFF) << (32 * i) for i, x in enumerate(limbs))


def from_int(value: int, count: int) -> list[int]:
    """The inverse of to_int, as signed int32 limbs."""
    out = []
    for _ in range(count):
        u = value & 0xFFFFFFFF
        out.append(u - (1 << 32) if u >= 1 << 31 else u)
        value >>= 32
    if value:
        raise ValueError("value does not fit in the limbs")
    return out


@dataclass(frozen=True)
class Decoded:
    tag: int
    magic: int
    scale: int
    used: int
    flags: int
    fingerprint: int
    value: int
    shadow: int | None  # the exact plaintext; None when absent or saturated


def decode(ct: Sequence[int], v: int) -> Decoded:
    word0 = int(ct[0]) & 0xFFFFFFFF
    word3 = int(ct[3]) & 0xFFFFFFFF
    used = int(ct[2])
    flags = word3 & 0xFF
    shadow = None
    if flags & FLAG_SHADOW and not flags & FLAG_SATURATED:
        count = int(ct[HEADER + v])
        mag = to_int(ct[HEADER + v + 1 : HEADER + v + 1 + abs(count)])
        shadow = -mag if count < 0 else mag
    return Decoded(
        tag=word0 & 0xFFFF,
        magic=word0 >> 16,
        scale=int(ct[1]),
        used=used,
        flags=flags,
        fingerprint=word3 >> 8,
        value=to_int(ct[HEADER : HEADER + used]),
        shadow=shadow,
    )
