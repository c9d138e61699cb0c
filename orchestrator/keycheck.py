"""Cipher parameters checked by the cipher library itself, through the binding, before any FMU
starts: a set the library refuses (lambda = 30 with rho' = 36) is a UserError naming the
component, where the FMU found it only at initialization (exit 1, a summary written)."""

from __future__ import annotations

from encdyn.errors import UserError
from encdyn.graph import Graph

# The encrypted models' cipher parameters (docs/fmu_contract.md) and the binding's names for them.
_PARAMS = {"lambda": "lambda_", "rho": "rho", "rhoPrime": "rho_prime", "resolution": "resolution"}


def check(g: Graph) -> None:
    from encdyn.cipher import CipherError, Context

    for name, comp in g.components.items():
        values = comp.resolved_parameters()
        if "cipher" not in values or not set(_PARAMS) <= set(values):
            continue
        kwargs = {arg: values[p] for p, arg in _PARAMS.items()}
        seed = values.get("seed")
        try:
            # the FMU's key for a fixed seed, so a valid set costs one key generation and no surprise
            with Context(values["cipher"], seed=seed if isinstance(seed, int) and seed >= 0 else 0,
                         diagnose=False, **kwargs):
                pass
        except CipherError as exc:
            shown = ", ".join(f"{p} = {values[p]}" for p in ("cipher", *_PARAMS))
            raise UserError(f"{g.name}: component '{name}': cipher parameters ({shown}) refused by the "
                            f"cipher library: {exc.message} ({exc.code_name})") from None
