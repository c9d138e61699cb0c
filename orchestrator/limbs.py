"""A packed ciphertext as it crosses an FMU boundary, read without the cipher library: what the
master and `encdyn audit` can tell from the limbs alone (layout: cipher_c/include/cipher.h)."""

from __future__ import annotations

from collections.abc import Sequence

MAGIC = 0x4544  # "ED", in the high 16 bits of limb 0
HEADER_LIMBS = 4
FLAGS_LIMB = 3  # low 8 bits: flags; high 24 bits: key fingerprint
USED_LIMB = 2
DIAGNOSTIC = 0x01 | 0x02  # CIPHER_CT_SHADOW | CIPHER_CT_SHADOW_SATURATED: a shadow plaintext rides along


def unsigned(limb: int) -> int:
    return int(limb) & 0xFFFFFFFF


def has_magic(ct: Sequence[int]) -> bool:
    return unsigned(ct[0]) >> 16 == MAGIC


def is_diagnostic(ct: Sequence[int]) -> bool:
    return bool(unsigned(ct[FLAGS_LIMB]) & DIAGNOSTIC)


def value(ct: Sequence[int]) -> int:
    """The ciphertext value c (its used value limbs, least significant first)."""
    used = max(0, min(int(ct[USED_LIMB]), len(ct) - HEADER_LIMBS))
    return sum(unsigned(x) << (32 * i) for i, x in enumerate(ct[HEADER_LIMBS:HEADER_LIMBS + used]))


def defect(ct: Sequence[int], modulus: int, tag: int | None = None) -> str | None:
    """Why these limbs are not a well-formed ciphertext without diagnosis whose value is below
    `modulus` (and carries nothing else: every limb past the value is 0), or None."""
    if not has_magic(ct):
        return f"limb 1 is {int(ct[0])}, not the ciphertext magic 0x{MAGIC:04x}"
    if tag is not None and unsigned(ct[0]) & 0xFFFF != tag:
        return f"scheme tag {unsigned(ct[0]) & 0xFFFF} (expected {tag}, the public file's scheme)"
    used = int(ct[USED_LIMB])
    if not 0 <= used <= len(ct) - HEADER_LIMBS:
        return f"{used} used value limbs in an array of {len(ct)} limbs"
    if is_diagnostic(ct):
        return "it carries the diagnostic flag: its shadow holds the plaintext"
    if value(ct) >= modulus:
        return f"its value has {value(ct).bit_length()} bits, not below N ({modulus.bit_length()} bits)"
    rest = [i for i in range(HEADER_LIMBS + used, len(ct)) if ct[i] != 0]
    if rest:
        return f"limb {rest[0] + 1} past its value is {int(ct[rest[0]])}, not 0"
    return None
