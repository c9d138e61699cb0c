"""`encdyn bound`: the limiting equation (1) for given security parameters."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from encdyn.annotation import read_annotation
from encdyn.bound import Bound, bound
from encdyn.bound_bfv import BfvBound, bfv_bound
from encdyn.errors import UserError, quoted


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "bound",
        help="evaluate the limiting equation (1): M, L, R and the side that is the minimum",
        description="Eq. (1) of the paper as written, with kappa = 2^(nu-1) and p = 2^(lambda-1) "
        "(the smallest nu-bit and lambda-bit numbers: the worst case).",
    )
    p.add_argument("--scheme", default="dyer", choices=("dyer", "seal-bfv"),
                   help="dyer: eq. (1) itself; seal-bfv: its BFV counterpart (docs/ciphers.md)")
    p.add_argument("--lambda", dest="lam", type=int, required=True,
                   help="dyer: bits of the prime p; seal-bfv: the security level (128, 192, 256)")
    p.add_argument("--nu", type=int, help="dyer: bits of the prime kappa (nu = rho' - rho)")
    p.add_argument("--rho", type=int, help="seal-bfv: bits of the plaintext modulus t = 2^rho")
    p.add_argument("--rho-prime", type=int, help="seal-bfv: bits of the coefficient modulus q")
    p.add_argument("--degree", type=int, help="multiplicative degree d of the polynomial")
    p.add_argument("--terms", type=int, help="number of terms n of the polynomial")
    p.add_argument("--fmu", type=Path, help="take d and n from this encrypted FMU's annotation "
                   "(with --output), instead of --degree and --terms")
    p.add_argument("--output", help="the encrypted output of --fmu whose polynomial to bound")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_run)


def _fmt(log2_x: float | None, signed: int = 1) -> str:
    if log2_x is None or log2_x == float("-inf"):
        return "0"
    sign = "-" if signed < 0 else ""
    if log2_x < 60:
        return f"{sign}{2.0**log2_x:.6g} (2^{log2_x:.3f})"
    return f"{sign}2^{log2_x:.3f}"


def render(b: Bound) -> str:
    lines = [
        f"eq. (1) with lambda={b.lam}, nu={b.nu}, d={b.degree}, n={b.terms}",
        f"  kappa = 2^{b.log2_kappa:g}, p = 2^{b.log2_p:g} (smallest nu- and lambda-bit values)",
        f"  L = kappa^(1/d)/(n+1)         = {_fmt(b.log2_L)}",
        f"  R = p^(1/d)/(n+1) - kappa^2   = {_fmt(b.log2_abs_R, b.R_sign)}",
        f"  minimum: {b.minimum}",
        f"  M = |min(L, R)|               = {_fmt(b.log2_M)}",
    ]
    if b.R_negative:
        lines.append("  WARNING: " + b.note())
    return "\n".join(lines)


def _polynomial(args: argparse.Namespace) -> tuple[int, int]:
    """d and n: given, or read from the FMU's annotation (model.json's encryptedOutputs)."""
    if args.fmu is None:
        if args.output is not None:
            raise UserError("--output: needs --fmu (the FMU whose output it names)")
        if args.degree is None or args.terms is None:
            raise UserError("expected --degree and --terms, or --fmu FMU --output NAME")
        return args.degree, args.terms
    if args.degree is not None or args.terms is not None:
        raise UserError("--fmu: give either --fmu with --output, or --degree and --terms, not both")
    if args.output is None:
        raise UserError(f"--fmu {args.fmu}: expected --output NAME, the encrypted output to bound")
    try:
        found_file = args.fmu.is_file()
    except OSError as exc:  # a path too long to look up
        raise UserError(f"--fmu {quoted(str(args.fmu))}: {exc.strerror} (expected an encrypted "
                        "FMU)") from None
    if not found_file:
        raise UserError(f"--fmu {args.fmu}: no such file (expected an encrypted FMU)")
    found = read_annotation(args.fmu)
    if found is None:
        raise UserError(f"--fmu {args.fmu}: the FMU has no EncDyn annotation of encrypted outputs "
                        "(expected an encrypted FMU built from a model.json with encryptedOutputs)")
    out = found.output(args.output, f"--output of {args.fmu}")
    return out.degree, out.terms


def render_bfv(b: BfvBound) -> str:
    m = "none: the noise budget is spent" if b.log2_M is None else _fmt(b.log2_M)
    return "\n".join([
        f"BFV bound (seal-bfv) at {b.security} bits, rho={b.rho}, rho'={b.rho_prime}, "
        f"d={b.degree}, n={b.terms}",
        f"  N = {b.ring}, q_data of {b.data_bits} bits, t = 2^{b.rho}",
        f"  L = t^(1/d)/(n+1)                        = {_fmt(b.log2_L)}",
        f"  noise budget: fresh {b.budget_fresh} bits - {b.degree - 1} x {b.budget_per_product} per product"
        f" - ceil(log2 n) = {b.budget_left} bits left",
        f"  minimum: {b.minimum}",
        f"  M                                        = {m}",
    ])


def _run(args: argparse.Namespace) -> int:
    degree, terms = _polynomial(args)
    if args.scheme == "seal-bfv":
        if args.rho is None or args.rho_prime is None or args.nu is not None:
            raise UserError("--scheme seal-bfv: expected --rho and --rho-prime (and no --nu)")
        from encdyn.cipher import CipherError  # loads numpy and the library: only when asked

        try:
            bb = bfv_bound(args.lam, args.rho, args.rho_prime, degree, terms)
        except CipherError as exc:
            raise UserError(f"--scheme seal-bfv: {exc.message}") from None
        print(json.dumps(bb.as_dict(), indent=2) if args.json else render_bfv(bb))
        return 0
    if args.nu is None or args.rho is not None or args.rho_prime is not None:
        raise UserError("--scheme dyer: expected --nu (and no --rho, --rho-prime)")
    b = bound(args.lam, args.nu, degree, terms)
    print(json.dumps(b.as_dict(), indent=2) if args.json else render(b))
    return 0
