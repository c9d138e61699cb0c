"""The ciphertext-only lattice attack on Dyer's scheme (encdyn.attacks.lattice) over key sizes,
at the paper's rho = 1, rho' = 36 (nu = 35): for each lambda, 5 keys of the cipher library (seeds
1..5), each attacked with the dimension the audit chooses from lambda, rho and rho'. Past
eta = 2048 bits (lambda >= 384 at rho' = 36) the keys are drawn here as the library draws them
(p a lambda-bit and kappa a nu-bit prime) except that q is a random odd eta-bit number, not a
prime: the lattice does not see whether q is prime, a prime q of 3712 to 28103 bits costs minutes
to hours on the shared machine, and the library refuses eta > 8192 (lambda >= 768) anyway.

    .venv/bin/python benchmarks/bench_dyer_lattice.py [--lambdas 128,192,...] [--docs docs/ciphers.md]

Prints one row per lambda (eta, ciphertexts t, lattice dimension t + 1, median attack time, keys
recovered) and the median time of key generation and encryption as the baseline of the same
run; --docs replaces
the table between the markers in docs/ciphers.md after each row. Run niced: the machine is shared."""

from __future__ import annotations

import argparse
import random
import statistics
import time
from pathlib import Path

from encdyn import atomic
from encdyn.attacks import lattice

LAMBDAS = (128, 192, 256, 384, 512, 768, 1024)
RHO, RHO_PRIME, KEYS = 1, 36, 5
BEGIN, END = "<!-- bench_dyer_lattice.py table -->", "<!-- end of the table -->"


LIBRARY_MAX_ETA = 2048  # larger: a stand-in key (the module's doc); the library's own limit is 8192


def _probable_prime(n: int, rng: random.Random) -> bool:
    if n % 2 == 0:
        return n == 2
    d, s = n - 1, 0
    while d % 2 == 0:
        d, s = d // 2, s + 1
    for _ in range(32):
        x = pow(rng.randrange(2, n - 1), d, n)
        if x not in (1, n - 1) and all((x := x * x % n) != n - 1 for _ in range(s - 1)):
            return False
    return True


def _prime(bits: int, rng: random.Random) -> int:
    while not _probable_prime(c := rng.getrandbits(bits) | 1 << (bits - 1) | 1, rng):
        pass
    return c


def attack_standin(lam: int, seed: int) -> tuple[float, float, bool, int]:
    """As attack_one, on a key drawn here (q not prime: see the module's doc)."""
    rng = random.Random(seed)
    start = time.perf_counter()
    d0 = lattice.Dyer(1, lam, RHO, RHO_PRIME)
    p, kappa = _prime(lam, rng), _prime(d0.nu, rng)
    q = rng.getrandbits(d0.eta) | 1 << (d0.eta - 1) | 1
    keygen = time.perf_counter() - start
    d = lattice.Dyer(p * q, lam, RHO, RHO_PRIME)
    t = lattice.ciphertexts_needed(d) or 0

    def enc(m: int) -> int:
        return (m + rng.randrange(kappa) * kappa + rng.randrange(q) * p) % d.N

    got = lattice.recover(d, [enc(2 * k) for k in range(t)], [[enc(60000) for _ in range(6)]])
    return keygen, got.seconds, (got.p, got.kappa) == (p, kappa), t


def attack_one(lam: int, seed: int) -> tuple[float, float, bool, int]:
    """(key generation s, attack s, recovered p and kappa exactly, t) for one key."""
    if lattice.Dyer(1, lam, RHO, RHO_PRIME).eta > LIBRARY_MAX_ETA:
        return attack_standin(lam, seed)
    start = time.perf_counter()
    got, ok = lattice.measure(lam, RHO, RHO_PRIME, seed)
    return time.perf_counter() - start - got.seconds, got.seconds, ok, got.ciphertexts


def row(lam: int) -> dict[str, object]:
    runs = [attack_one(lam, seed) for seed in range(1, KEYS + 1)]
    d = lattice.Dyer(1, lam, RHO, RHO_PRIME)
    return {"lambda": lam, "eta": d.eta, "t": runs[0][3], "dimension": runs[0][3] + 1,
            "attack_s": statistics.median(r[1] for r in runs),
            "keygen_s": statistics.median(r[0] for r in runs), "recovered": sum(r[2] for r in runs),
            "keys": "library" if d.eta <= LIBRARY_MAX_ETA else "q not prime"}


def table(rows: list[dict[str, object]]) -> str:
    lines = ["| λ | η = ⌊λ²/ρ′⌋ − λ | ciphertexts t | lattice dimension | attack (median of 5) | "
             "keys recovered | keys from | key generation (median) |",
             "| ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: |"]
    lines += [f"| {r['lambda']} | {r['eta']} | {r['t']} | {r['dimension']} | {r['attack_s']:.3g} s | "
              f"{r['recovered']}/{KEYS} | {r['keys']} | {r['keygen_s']:.3g} s |" for r in rows]
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lambdas", default=",".join(map(str, LAMBDAS)))
    ap.add_argument("--docs", type=Path, help=f"replace the table between {BEGIN} and {END} in this file")
    args = ap.parse_args()
    rows = []
    for lam in map(int, args.lambdas.split(",")):
        rows.append(row(lam))
        r = rows[-1]
        print(f"lambda {lam}: eta {r['eta']}, t {r['t']}, dimension {r['dimension']}, attack median "
              f"{r['attack_s']:.3g} s, recovered {r['recovered']}/{KEYS}; baseline key generation "
              f"{r['keygen_s']:.3g} s (attack/keygen {float(r['attack_s']) / float(r['keygen_s']):.2g})",
              flush=True)
        if args.docs is not None:
            text = args.docs.read_text()
            head, rest = text.split(BEGIN + "\n", 1)
            atomic.write_text(args.docs, head + BEGIN + "\n" + table(rows) + END + rest.split(END, 1)[1])


if __name__ == "__main__":
    main()
