"""A packed ciphertext as it crosses an FMU boundary, read without the cipher library: the
diagnostic flag the master reports and the value `encdyn audit` attacks (layout:
cipher_c/include/cipher.h). Whether limbs are a well-formed ciphertext is the library's call
(cipher_unpack), not this module's."""

from __future__ import annotations

from collections.abc import Sequence

HEADER_LIMBS = 4
FLAGS_LIMB = 3  # low 8 bits: flags; high 24 bits: key fingerprint
USED_LIMB = 2
DIAGNOSTIC = 0x01 | 0x02  # CIPHER_CT_SHADOW | CIPHER_CT_SHADOW_SATURATED: a shadow plaintext rides along


def unsigned(limb: int) -> int:
    return int(limb) & 0xFFFFFFFF


def is_diagnostic(ct: Sequence[int]) -> bool:
    return bool(unsigned(ct[FLAGS_LIMB]) & DIAGNOSTIC)


def value(ct: Sequence[int]) -> int:
    """The ciphertext value c (its used value limbs, least significant first)."""
    used = max(0, min(int(ct[USED_LIMB]), len(ct) - HEADER_LIMBS))
    return sum(unsigned(x) << (32 * i) for i, x in enumerate(ct[HEADER_LIMBS:HEADER_LIMBS + used]))
