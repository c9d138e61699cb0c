"""Cipher library latency beside two baselines measured in the same run.

Builds and runs benchmarks/bench_cipher.c (per-operation medians of the C library and the GMP
floor, mpz_mul + mpz_mod on the same operands), times a pure-Python big-int implementation of the
same operations on operands of the same bit sizes, and prints one Markdown table. When SEAL is
built (scripts/build_seal.sh), benchmarks/bench_seal.cpp adds a second: seal-bfv and seal-ckks
through the cipher ABI beside SEAL called directly from C++ in the same run, N = 4096, 8192, 16384.

    .venv/bin/python benchmarks/bench_cipher.py [--quick] [--no-build]
"""

from __future__ import annotations

import argparse
import math
import secrets
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILD = ROOT / "build" / "bench"
OPS = ("encrypt", "add", "mul", "decrypt")


@dataclass
class Config:
    sizes: tuple[int, ...] = ()
    ops: dict[str, float] = field(default_factory=dict)
    floor: float = 0.0


def build() -> Path:
    subprocess.run(
        ["cmake", "-S", str(ROOT / "cipher_c"), "-B", str(BUILD), "-DCMAKE_BUILD_TYPE=Release"],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    targets = ["bench_cipher"] + (["bench_seal"] if (ROOT / "build" / "deps" / "seal").is_dir() else [])
    subprocess.run(
        ["cmake", "--build", str(BUILD), "--target", *targets, "-j2"], check=True,
        stdout=subprocess.DEVNULL,
    )
    return BUILD / "bin" / "bench_cipher"


def seal_table(exe: Path, quick: bool) -> str | None:
    """The ABI beside SEAL directly: one row per scheme, ring and operation."""
    if not exe.exists():
        return None
    out = subprocess.run([str(exe), *(["quick"] if quick else [])], check=True, capture_output=True,
                         text=True).stdout
    rows = ["| scheme | N | operation | cipher ABI (ms) | SEAL direct (ms) | ABI / direct |",
            "| --- | ---: | --- | ---: | ---: | ---: |"]
    for line in out.splitlines():
        _, scheme, ring, op, abi, direct = line.split("\t")
        rows.append(f"| {scheme} | {ring} | {op} | {float(abi) / 1e6:.3f} | {float(direct) / 1e6:.3f} "
                    f"| {float(abi) / float(direct):.2f} |")
    return "\n".join(rows)


def run_c(exe: Path, quick: bool) -> tuple[dict[str, Config], dict[str, float]]:
    out = subprocess.run([str(exe), *(["quick"] if quick else [])], check=True, capture_output=True,
                         text=True).stdout
    configs: dict[str, Config] = {}
    duffing: dict[str, float] = {}
    for line in out.splitlines():
        kind, label, *rest = line.split("\t")
        if kind == "duffing":
            duffing[label] = float(rest[0])
            continue
        cfg = configs.setdefault(label, Config())
        if kind == "sizes":
            cfg.sizes = tuple(int(v) for v in rest)
        elif kind == "op":
            cfg.ops[rest[0]] = float(rest[1])
        elif kind == "floor":
            cfg.floor = float(rest[0])
    return configs, duffing


def median_ns(fn: Callable[[], object], samples: int) -> float:
    """Median per-call time over batches sized to about 2 ms each."""
    fn()
    t0 = time.perf_counter_ns()
    fn()
    batch = max(1, int(2e6 / max(1, time.perf_counter_ns() - t0)))
    values = []
    for _ in range(samples):
        t0 = time.perf_counter_ns()
        for _ in range(batch):
            fn()
        values.append((time.perf_counter_ns() - t0) / batch)
    return statistics.median(values)


def odd_of_bits(bits: int) -> int:
    """A random odd integer of exactly `bits` bits: primality does not change big-int timing."""
    return secrets.randbits(bits) | (1 << (bits - 1)) | 1


def centred(x: int, m: int) -> int:
    r = x % m
    return r - m if r > m // 2 else r


class PyDyer:
    """The seed's Dyer scheme on Python ints (Enc m + s kappa + r p mod N, Dec mod p then kappa)."""

    def __init__(self, p_bits: int, kappa_bits: int, q_bits: int) -> None:
        self.p, self.kappa, self.q = odd_of_bits(p_bits), odd_of_bits(kappa_bits), odd_of_bits(q_bits)
        self.N = self.p * self.q

    def encrypt(self, m: int) -> int:
        return (m + secrets.randbelow(self.kappa) * self.kappa + secrets.randbelow(self.q) * self.p) % self.N

    def add(self, a: int, b: int) -> int:
        return (a + b) % self.N

    def mul(self, a: int, b: int) -> int:
        return a * b % self.N

    def decrypt(self, c: int) -> int:
        return centred(centred(c, self.p), self.kappa)


class PyPaillier:
    """Paillier with g = N + 1 on Python ints, with the library's CRT shortcuts (r^N and
    decryption modulo p^2 and q^2), on factors of the key's sizes."""

    def __init__(self, n_bits: int) -> None:
        self.p, self.q = odd_of_bits(n_bits // 2), odd_of_bits(n_bits // 2)
        self.N = self.p * self.q
        self.N2 = self.N * self.N
        self.p2, self.q2 = self.p * self.p, self.q * self.q
        self.ep, self.eq = self.N % (self.p * (self.p - 1)), self.N % (self.q * (self.q - 1))
        self.hp, self.hq = secrets.randbelow(self.p), secrets.randbelow(self.q)
        self.qinv, self.q2inv = secrets.randbelow(self.p), secrets.randbelow(self.p2)

    def encrypt(self, m: int) -> int:
        r = secrets.randbelow(self.N - 1) + 1
        xp, xq = pow(r, self.ep, self.p2), pow(r, self.eq, self.q2)
        rn = xq + self.q2 * ((xp - xq) * self.q2inv % self.p2)
        return (1 + m % self.N * self.N) * rn % self.N2

    def add(self, a: int, b: int) -> int:
        return a * b % self.N2

    def decrypt(self, c: int) -> int:
        mp = (pow(c, self.p - 1, self.p2) - 1) // self.p * self.hp % self.p
        mq = (pow(c, self.q - 1, self.q2) - 1) // self.q * self.hq % self.q
        return centred(mq + self.q * ((mp - mq) * self.qinv % self.p), self.N)


def python_ops(label: str, cfg: Config, samples: int) -> dict[str, float]:
    p_bits, kappa_bits, q_bits, _, n_bits = cfg.sizes
    scheme: PyDyer | PyPaillier = (
        PyPaillier(n_bits) if label.startswith("paillier") else PyDyer(p_bits, kappa_bits, q_bits)
    )
    a, b = scheme.encrypt(1500), scheme.encrypt(-750)
    ops: dict[str, Callable[[], object]] = {
        "encrypt": lambda: scheme.encrypt(round(1.25 / 0.001)),
        "add": lambda: scheme.add(a, b),
        "decrypt": lambda: scheme.decrypt(a),
    }
    if isinstance(scheme, PyDyer):
        ops["mul"] = lambda: scheme.mul(a, b)
    return {name: median_ns(fn, samples) for name, fn in ops.items()}


def python_duffing(cfg: Config, samples: int) -> float:
    """The same Duffing step as bench_cipher.c (6 encryptions, 6 products, 5 sums, 2 decryptions)."""
    p_bits, kappa_bits, q_bits, _, _ = cfg.sizes
    s = PyDyer(p_bits, kappa_bits, q_bits)
    res = 0.005
    gamma, mdelta, malpha, mbeta, ts = (s.encrypt(round(v / res)) for v in (0.3, -0.2, 1.0, -1.0, 0.01))
    state = {"x": 0.5, "v": -0.25, "t": 0.0}

    def step() -> None:
        x, v = state["x"], state["v"]
        ex, ev = s.encrypt(round(x / res)), s.encrypt(round(v / res))
        ex3, ecos = s.encrypt(round(x**3 / res)), s.encrypt(round(math.cos(1.2 * state["t"]) / res))
        acc = s.add(s.add(s.add(s.mul(gamma, ecos), s.mul(mdelta, ev)), s.mul(malpha, ex)),
                    s.mul(mbeta, ex3))
        v3 = s.add(s.mul(ts, acc), s.encrypt(round(v / res**3)))
        x2 = s.add(s.mul(ts, ev), s.encrypt(round(x / res**2)))
        state["v"], state["x"] = s.decrypt(v3) * res**3, s.decrypt(x2) * res**2
        state["t"] += 0.01

    return median_ns(step, samples)


def table(configs: dict[str, Config], duffing: dict[str, float], samples: int) -> str:
    rows = [
        "| scheme | operation | library (µs) | GMP floor (µs) | library / floor | pure Python (µs) "
        "| Python / library |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    for label, cfg in configs.items():
        py = python_ops(label, cfg, samples)
        for op in OPS:
            if op not in cfg.ops:
                rows.append(f"| {label} | {op} | unsupported | | | | |")
                continue
            lib = cfg.ops[op]
            rows.append(
                f"| {label} | {op} | {lib / 1e3:.3f} | {cfg.floor / 1e3:.3f} | {lib / cfg.floor:.2f} "
                f"| {py[op] / 1e3:.3f} | {py[op] / lib:.1f} |"
            )
    dyer256 = configs["dyer-256-36"]
    py_step = python_duffing(dyer256, samples)
    for diag in ("off", "on"):
        lib = duffing[diag]
        rows.append(
            f"| dyer-256-36 | Duffing step, diagnosis {diag} | {lib / 1e3:.2f} | | | "
            f"{py_step / 1e3:.2f} | {py_step / lib:.1f} |"
        )
    return "\n".join(rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer samples")
    ap.add_argument("--no-build", action="store_true", help="use the existing build/bench binary")
    args = ap.parse_args()
    exe = BUILD / "bin" / "bench_cipher" if args.no_build else build()
    configs, duffing = run_c(exe, args.quick)
    samples = 7 if args.quick else 21
    print(f"cipher benchmark, {time.strftime('%Y-%m-%d')}, medians of {samples}+ batches")
    print(table(configs, duffing, samples))
    step = duffing["off"] / 1e3
    d256 = configs["dyer-256-36"]
    print(f"\nDuffing step (diagnosis off): {step:.1f} µs (target < 30 µs); "
          f"dyer-256-36 mul / GMP floor: {d256.ops['mul'] / d256.floor:.2f} (target <= 1.5)")
    lattice = seal_table(exe.parent / "bench_seal", args.quick)
    if lattice is not None:
        print("\nseal-bfv / seal-ckks at 128 bits (medians; mul relinearizes, and rescales in CKKS)")
        print(lattice)
    return 0


if __name__ == "__main__":
    sys.exit(main())
