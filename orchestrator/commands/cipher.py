"""`encdyn cipher info`: what a cipher configuration or a public key file gives (derived
parameters, key and ciphertext sizes, capabilities, a security estimate) without ever showing
secret key material; `encdyn cipher keygen`: a secret key file (mode 0600) and its public file.

The binding (numpy, ctypes, the library) is imported where used, so that parsing the command
line and `--help` cost only argparse."""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from encdyn import backends, security
from encdyn.atomic import write_new
from encdyn.errors import UserError

if TYPE_CHECKING:
    from encdyn.cipher import Capability, Context

# Key values whose sizes the schemes report (cipher_key_bits); a name a scheme lacks is skipped.
KEY_NAMES = ("p", "kappa", "q", "N", "N2", "modulus")
# what a SEAL backend's context tells (cipher_c/backends/seal_common.hpp, kValueNames)
LATTICE_NAMES = ("security", "N", "q_bits", "data_bits", "levels", "public_key_bytes", "relin_keys_bytes",
                 "secret_key_bytes")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("cipher", help="inspect cipher backends and parameters")
    sub = parser.add_subparsers(dest="cipher_command", required=True, metavar="ACTION")
    info = sub.add_parser(
        "info",
        help="sizes, capabilities and a security estimate of a cipher configuration",
        description="Create a context (no key material is shown) and report what it gives.",
    )
    info.add_argument(
        "file", nargs="?", type=Path, default=None, help="a public key file (KEY.pub) to describe instead"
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
    info.add_argument("--insecure", action="store_true",
                      help="seal-*: accept a lambda other than 128, 192, 256 (no security check)")
    info.add_argument("--json", action="store_true", help="print one JSON object")
    info.set_defaults(func=run_info)

    keygen = sub.add_parser(
        "keygen",
        help="write a secret key file (mode 0600) and its public file KEY.pub",
        description="Generate a key and write it as KEY (secret, mode 0600) and KEY.pub (public: "
        "scheme, N, lambda, rho, rho', resolution, wire limbs, key id). Never overwrites a file.",
    )
    keygen.add_argument("--scheme", required=True, help="backend",
                        choices=("dyer", "paillier", "plain", "seal-bfv", "seal-ckks"))
    keygen.add_argument(
        "--lambda", dest="lambda_", type=int, default=256, help="dyer: bits of p; paillier: bits of N"
    )
    keygen.add_argument("--rho", type=int, default=1, help="dyer: rho of Gen")
    keygen.add_argument("--rho-prime", type=int, default=36, help="dyer: rho' of Gen (nu = rho' - rho)")
    keygen.add_argument("--resolution", type=float, default=0.005, help="encoder resolution Delta")
    keygen.add_argument("--seed", type=int, default=None, help="key generator seed (default: OS entropy)")
    keygen.add_argument("--out", type=Path, required=True, help="the secret key file; KEY.pub goes beside it")
    keygen.set_defaults(func=run_keygen)


def _context(args: argparse.Namespace, *, expose_key: bool = False) -> Context:
    from encdyn.cipher import CipherError, Context

    # a path on this command line is the user's own choice: allowed, resolved against the cwd
    scheme = str(backends.allow(args.scheme)) if "/" in args.scheme else args.scheme
    try:
        if getattr(args, "file", None) is not None:
            return Context.from_key_file(args.file, want="public", diagnose=False)
        return Context(
            scheme,
            lambda_=args.lambda_,
            rho=args.rho,
            rho_prime=args.rho_prime,
            resolution=args.resolution,
            seed=args.seed,
            diagnose=False,
            expose_key=expose_key,
            insecure=getattr(args, "insecure", False),
        )
    except CipherError as exc:
        raise UserError(f"{exc.message} ({exc.code_name})") from None


def _key_fields(text: str) -> dict[str, str]:
    """The public file's lines as name -> value (the format of docs/split.md)."""
    return dict(line.split(" ", 1) for line in text.splitlines() if " " in line)


def describe(args: argparse.Namespace) -> dict[str, Any]:
    """Everything `info` reports, as a JSON-ready dict."""
    from encdyn.cipher import Capability, CipherError

    ctx = _context(args)
    if args.file is not None:
        fields = _key_fields(ctx.key_text())
        args.lambda_, args.rho, args.rho_prime = (int(fields[k]) for k in ("lambda", "rho", "rho_prime"))
        args.seed = None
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
            "wire_limbs": ctx.wire_limbs,
            "key_id": ctx.key_id,
            "capabilities": [c.name.lower() for c in Capability if c in ctx.capabilities],
        }
        if args.file is not None:
            out["file"] = str(args.file)
            del out["parameters"]["seed"]
            # the secret sizes follow from the parameters, as for a configuration
            out["key_bits"] = _sizes(ctx.scheme, args) | bits
        if ctx.scheme == "dyer":
            out["parameters"] |= {"rho": args.rho, "rho_prime": args.rho_prime}
            # Eqs (10) and (11) of the seed's appendix.
            out["nu"] = args.rho_prime - args.rho
            out["eta"] = args.lambda_**2 // args.rho_prime - args.lambda_
        if ctx.scheme.startswith("seal-"):
            out["parameters"] |= {"rho": args.rho, "rho_prime": args.rho_prime}
            out["lattice"] = {name: ctx.public_export(name) for name in LATTICE_NAMES}
            out["lattice"]["ciphertext_bytes"] = ctx.max_bytes - 4 * (ctx.ct_limbs - ctx.wire_limbs)
            out["security"] = _lattice_security(out["lattice"])
        else:
            out["security"] = _security(ctx.capabilities, out["key_bits"])
        if ctx.scheme == "dyer":
            out["security"]["lattice_attack"] = _lattice(args.lambda_, args.rho, args.rho_prime)
    return out


def _lattice(lambda_: int, rho: int, rho_prime: int) -> dict[str, Any]:
    """The audit's lattice attack (docs/split.md), measured on a fresh key of these sizes: what
    breaks Dyer's scheme, where the factoring estimate above does not apply."""
    from encdyn.attacks import lattice

    got, ok = lattice.measure(lambda_, rho, rho_prime)
    return {"ciphertexts": got.ciphertexts, "dimension": got.ciphertexts + 1 if got.ciphertexts else 0,
            "seconds": round(got.seconds, 4), "key_recovered": ok}


def _lattice_security(lat: dict[str, int]) -> dict[str, Any]:
    level = lat["security"]
    if level == 0:
        return {"level_bits": 0, "description": "none checked: insecure parameters (the insecure flag)",
                "warnings": ["no security level was checked: these parameters may be broken"]}
    return {"level_bits": level, "warnings": [],
            "description": f"{level} bits: SEAL 4.1.2's HomomorphicEncryption.org check passed for "
                           f"N = {lat['N']}, log2 q = {lat['q_bits']}"}


def _sizes(scheme: str, args: argparse.Namespace) -> dict[str, int]:
    if scheme == "dyer":
        eta = args.lambda_**2 // args.rho_prime - args.lambda_
        return {"p": args.lambda_, "kappa": args.rho_prime - args.rho, "q": eta}
    if scheme == "paillier":
        return {"p": args.lambda_ // 2, "q": args.lambda_ // 2}
    return {}


def _security(capabilities: Capability, bits: dict[str, int]) -> dict[str, Any]:
    from encdyn.cipher import Capability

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
    if "lattice" in info:
        lat = info["lattice"]
        rows += [("ring", f"N = {lat['N']}, q of {lat['q_bits']} bits ({lat['data_bits']} for data)"
                  + (f", {lat['levels']} levels" if lat["levels"] else "")),
                 ("sizes", f"ciphertext {lat['ciphertext_bytes']} B, public key {lat['public_key_bytes']} B, "
                  f"relinearization keys {lat['relin_keys_bytes']} B, "
                  f"secret key {lat['secret_key_bytes']} B")]
    else:
        rows += [(f"bits {k}", v) for k, v in info["key_bits"].items()]
    rows += [
        ("limbs", f"{info['ct_limbs']} per ciphertext ({info['value_limbs']} value limbs)"),
        ("wire limbs", f"{info['wire_limbs']} per ciphertext without shadow"),
        ("key id", info["key_id"]),
        ("capabilities", " ".join(info["capabilities"])),
        ("security", info["security"]["description"]),
    ]
    if (lat := info["security"].get("lattice_attack")) is not None:
        rows.append(("lattice", f"key recovered from {lat['ciphertexts']} ciphertexts in {lat['seconds']} s "
                     f"(LLL, dimension {lat['dimension']}, measured now): the estimate above does not "
                     "apply" if lat["key_recovered"] else f"no key recovered with {lat['ciphertexts']} "
                     "ciphertexts"))
    if "file" in info:
        rows.insert(0, ("file", info["file"]))
        p = info["parameters"]
        rows.insert(2, ("parameters", " ".join(f"{k} {v}" for k, v in p.items())))
    lines = [f"{k:<14}{v}" for k, v in rows]
    lines += [f"warning: {w}" for w in info["security"]["warnings"]]
    return "\n".join(lines)


def run_info(args: argparse.Namespace) -> int:
    info = describe(args)
    print(json.dumps(info, indent=2) if args.json else _text(info))
    return 0


def run_keygen(args: argparse.Namespace) -> int:
    key: Path = args.out
    if not key.name:  # "" and "." name no file to write to
        raise UserError(f"--out: expected the path of a key file to create (a file name, not a directory), "
                        f"got '{args.out}'")
    pub = key.with_name(key.name + ".pub")
    for path in (key, pub):
        if os.path.lexists(path):
            raise UserError(f"--out: {path} exists; keygen never overwrites a key file")
    if not key.parent.is_dir():
        raise UserError(f"--out: directory {key.parent} does not exist")
    args.file = None
    with _context(args, expose_key=True) as ctx:
        public = ctx.key_text()
        try:
            write_new(pub, public, 0o644)
            write_new(key, ctx.key_text(secret=True), 0o600)
        except FileExistsError as exc:
            raise UserError(f"--out: {exc.filename} appeared while writing; nothing overwritten") from None
        except OSError as exc:
            raise UserError(f"--out: cannot write {exc.filename}: {exc.strerror}") from None
        print(f"wrote {key} (secret, mode 0600) and {pub} (public): scheme {ctx.scheme}, "
              f"key id {ctx.key_id}")
    return 0
