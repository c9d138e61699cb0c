"""`encdyn cipher info`: what a cipher configuration gives (derived parameters, key and ciphertext
sizes, capabilities, a security estimate) without ever showing key material.

The binding (numpy, ctypes, the library) is imported where used, so that parsing the command
line and `--help` cost only argparse."""

from __future__ import annotations

import argparse
import json
from typing import TYPE_CHECKING, Any

from orchestrator import security
from orchestrator.errors import UserError

if TYPE_CHECKING:
    from orchestrator.cipher import Capability

# Key values whose sizes the schemes report (cipher_key_bits); a name a scheme lacks is skipped.
KEY_NAMES = ("p", "kappa", "q", "N", "N2", "modulus")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("cipher", help="inspect cipher backends and parameters")
    sub = parser.add_subparsers(dest="cipher_command", required=True, metavar="ACTION")
    info = sub.add_parser(
        "info",
        help="sizes, capabilities and a security estimate of a cipher configuration",
        description="Create a context (no key material is shown) and report what it gives.",
    )
    info.add_argument("--scheme", default="dyer", help="backend name (dyer, plain, paillier) or path")
    info.add_argument(
        "--lambda", dest="lambda_", type=int, default=256, help="dyer: bits of p; paillier: bits of N"
    )
    info.add_argument("--rho", type=int, default=1, help="dyer: rho of Gen")
    info.add_argument("--rho-prime", type=int, default=36, help="dyer: rho' of Gen (nu = rho' - rho)")
    info.add_argument("--resolution", type=float, default=0.005, help="encoder resolution Delta")
    info.add_argument(
        "--seed", type=int, default=None, help="seed of the key generator (default: OS entropy)"
    )
    info.add_argument("--json", action="store_true", help="print one JSON object")
    info.set_defaults(func=run_info)


def describe(args: argparse.Namespace) -> dict[str, Any]:
    """Everything `info` reports, as a JSON-ready dict."""
    from orchestrator.cipher import Capability, CipherError, Context

    try:
        ctx = Context(
            args.scheme,
            lambda_=args.lambda_,
            rho=args.rho,
            rho_prime=args.rho_prime,
            resolution=args.resolution,
            seed=args.seed,
            diagnose=False,
        )
    except CipherError as exc:
        raise UserError(f"{exc.message} ({exc.code_name})") from None
    with ctx:
        bits = {}
        for name in KEY_NAMES:
            try:
                bits[name] = ctx.key_bits(name)
            except CipherError:
                continue
        out: dict[str, Any] = {
            "scheme": ctx.scheme,
            "parameters": {"lambda": args.lambda_, "resolution": ctx.resolution, "seed": args.seed},
            "key_bits": bits,
            "value_limbs": ctx.value_limbs,
            "ct_limbs": ctx.ct_limbs,
            "capabilities": [c.name.lower() for c in Capability if c in ctx.capabilities],
        }
        if ctx.scheme == "dyer":
            out["parameters"] |= {"rho": args.rho, "rho_prime": args.rho_prime}
            # Eqs (10) and (11) of the seed's appendix.
            out["nu"] = args.rho_prime - args.rho
            out["eta"] = args.lambda_**2 // args.rho_prime - args.lambda_
        out["security"] = _security(ctx.capabilities, bits)
    return out


def _security(capabilities: Capability, bits: dict[str, int]) -> dict[str, Any]:
    from orchestrator.cipher import Capability

    if Capability.ENCRYPTED not in capabilities or "N" not in bits:
        return {
            "level_bits": 0,
            "description": "none: this scheme does not encrypt",
            "warnings": ["this scheme does not encrypt: values travel in the clear"],
        }
    factor = min((bits[k] for k in ("p", "q") if k in bits), default=None)
    est = security.estimate(bits["N"], factor)
    return {
        "modulus_bits": est.modulus_bits,
        "smallest_factor_bits": est.smallest_factor_bits,
        "level_bits": round(est.level, 1),
        "nist_at_least": est.nist_at_least,
        "nist_below": est.nist_below,
        "nist_interpolated_bits": round(est.nist_interpolated, 1),
        "ecm_bits": round(est.ecm, 1),
        "description": est.describe(),
        "warnings": list(est.warnings),
    }


def _text(info: dict[str, Any]) -> str:
    rows: list[tuple[str, object]] = [("scheme", info["scheme"])]
    if "nu" in info:
        rows += [("nu", info["nu"]), ("eta", info["eta"])]
    rows += [(f"bits {k}", v) for k, v in info["key_bits"].items()]
    rows += [
        ("limbs", f"{info['ct_limbs']} per ciphertext ({info['value_limbs']} value limbs)"),
        ("capabilities", " ".join(info["capabilities"])),
        ("security", info["security"]["description"]),
    ]
    lines = [f"{k:<14}{v}" for k, v in rows]
    lines += [f"warning: {w}" for w in info["security"]["warnings"]]
    return "\n".join(lines)


def run_info(args: argparse.Namespace) -> int:
    info = describe(args)
    print(json.dumps(info, indent=2) if args.json else _text(info))
    return 0
