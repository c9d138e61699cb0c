"""The noise rule under attack (docs/split.md): two key holders of one system seeded alike hold
one key, and the audit's repeat and noise-reuse attacks, run on everything the evaluator saw,
find nothing; the same attacks fire on the shared stream the key holders drew before each got a
stream of its own (two contexts of one seed on the default stream, built here)."""

from __future__ import annotations

import json

import inputs as mk

from encdyn import cli, limbs
from encdyn.attacks import reuse
from encdyn.attacks.evidence import Evidence, Public
from encdyn.cipher import Context
from encdyn.graph import Connection, VarRef

REUSE = "no two ciphertexts differ by less than 2^256 modulo the modulus (noise reuse)"
REPEAT = "no ciphertext repeats anywhere (all signals, steps and directions)"


def test_two_key_holders_with_one_seed_share_no_noise(tmp_path, capsys):
    def one_seed(g):
        for holder in ("site_m", "site_s"):
            g["components"][holder]["parameters"]["seed"] = 7
        g["components"]["cloud"]["parameters"]["publicFile"] = str(public)
        del g["reference"]

    public = tmp_path / "k.pub"
    with Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=7, diagnose=False) as ctx:
        public.write_text(ctx.key_text())
    graph = mk.graph(tmp_path, "teleop_split", edit=one_seed, stop=0.4)
    assert cli.main(["audit", str(graph), "--json", str(tmp_path / "f.json")]) == 1  # the key falls
    checks = {c["check"]: c["finding"] for c in json.loads((tmp_path / "f.json").read_text())["checks"]}
    assert checks[REUSE] is None and checks[REPEAT] is None
    capsys.readouterr()


def test_a_shared_stream_is_found_by_the_same_attack():
    cx = Connection(VarRef("site_m", "cxm"), VarRef("cloud", "cxm"), 0)
    cs = Connection(VarRef("site_s", "cxs"), VarRef("cloud", "cxs"), 0)
    with Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=7, diagnose=False) as a, \
            Context("dyer", lambda_=128, rho=1, rho_prime=32, seed=7, diagnose=False) as b:
        series = {c: [[int(v) for v in ctx.encrypt(0.01 * k + shift, 1).limbs] for k in range(20)]
                  for c, ctx, shift in ((cx, a, 0.0), (cs, b, 0.5))}
        public = Public(mk.EXAMPLES, "dyer", a.public_export("N"), True)
    ev = Evidence(entering=series, leaving={}, scalars_in=[], parameters={}, refused=0, public=public)
    # one draw per point for both: c_s - c_m = 0.5 / 0.005 = 100 at every point, nothing else close
    _, pairs = reuse._pairs(ev, public.modulus, 1 << 256)
    assert sorted((a.point, b.point, d) for a, b, d in pairs) == [(k, k, 100) for k in range(20)]
    assert reuse.noise_reuse(ev).finding.startswith("20 pairs of ciphertexts differ by little: ")
    assert limbs.value(series[cs][3]) - limbs.value(series[cx][3]) == 100
