"""Glue between the binding and the models: model keys from a context created with
expose_key=True, and ciphertexts decoded by the model's own reading of cipher.h's layout."""

from __future__ import annotations

from encdyn.cipher import Ciphertext, Context
from pyref import dyer, limbs, paillier


def dyer_key(ctx: Context) -> dyer.Key:
    return dyer.Key(p=ctx.secret_export("p"), kappa=ctx.secret_export("kappa"), q=ctx.secret_export("q"))


def paillier_key(ctx: Context) -> paillier.Key:
    return paillier.Key(p=ctx.secret_export("p"), q=ctx.secret_export("q"))


def decode(ct: Ciphertext) -> limbs.Decoded:
    return limbs.decode(ct.limbs.tolist(), ct.context.value_limbs)
