"""The encrypted FMUs' cipher parameters: backend switching without a rebuild, documented
errors, key reuse across fmi2Reset, independent instances, and no leaks over many life cycles."""

from __future__ import annotations

import json
import shutil
import zipfile
from pathlib import Path

import pytest
from duffing_reference import P, quantized
from fmpy import read_model_description
from fmu_helpers import ENCRYPTED, LEAK_RUNS, MODELS
from fmu_support import Instance, call_fails, valgrind_driver

DUFFING = "DuffingEncrypted.fmu"


def duffing_run(inst: Instance, steps: int = 20, **params) -> tuple[list[tuple[float, float]], int]:
    inst.init(**params)
    out = []
    for _ in range(steps):
        inst.step(0.01)
        out.append(tuple(inst.get("x", "v")))
    return out, inst.get("maxNoiseBits")[0]


@pytest.fixture
def dyer_copy(built_fmu_dir, tmp_path, monkeypatch) -> Path:
    """The dyer backend under another name, outside the FMU, allowed by the user to be loaded."""
    target = tmp_path / "libcipher_elsewhere.so"
    with zipfile.ZipFile(built_fmu_dir / DUFFING) as z:
        target.write_bytes(z.read("binaries/linux64/libcipher_dyer.so"))
    monkeypatch.setenv("ENCDYN_ALLOW_BACKENDS", str(target))
    return target


def test_cipher_parameter_switches_backend(built_fmu_dir, dyer_copy):
    expected = quantized(P, 20, 0.005)
    for cipher, encrypted in (("plain", False), ("dyer", True), (str(dyer_copy), True)):
        inst = Instance(built_fmu_dir / DUFFING)
        got, noise_bits = duffing_run(inst, cipher=cipher, seed=1)
        inst.close()
        assert got == expected, cipher
        assert (noise_bits > 0) is encrypted, cipher  # plain has no noise; dyer's real ciphertexts do
    inst = Instance(built_fmu_dir / DUFFING)  # the copy's bare name is not in the FMU: not found
    assert call_fails(inst.init, cipher="elsewhere")
    assert "cipher = 'elsewhere'" in inst.messages()
    inst.close()


BAD = [
    ({"lambda": 128, "rhoPrime": 128}, "rhoPrime = 128"),
    ({"resolution": 0.0}, "resolution = 0"),
    ({"resolution": -0.01}, "resolution = -0.01"),
    ({"cipher": "nosuchcipher"}, "cipher = 'nosuchcipher'"),
    ({"cipher": "/nonexistent/libcipher_dyer.so"}, "/nonexistent/libcipher_dyer.so"),
    ({"cipher": "paillier"}, "cannot multiply ciphertexts"),
]


@pytest.mark.parametrize(
    ("fmu", "params", "named"),
    [(f, p, n) for f in (DUFFING, "TeleopControllerEncrypted.fmu") for p, n in BAD],
)
def test_bad_cipher_parameters_are_errors_naming_them(built_fmu_dir, fmu, params, named):
    inst = Instance(built_fmu_dir / fmu)
    assert call_fails(inst.init, **params)
    log = inst.messages()
    assert "fmi2ExitInitializationMode: cipher parameters" in log and named in log, log
    inst.slave.reset()  # a reused instance recovers: the next point of a sweep runs
    inst.init(cipher="plain")
    inst.step(0.02)
    assert inst.get("overflowEvents") == [0]
    inst.close()


def test_reset_keeps_the_key_only_for_unchanged_seeded_parameters(built_fmu_dir, dyer_copy):
    inst = Instance(built_fmu_dir / DUFFING)
    first, _ = duffing_run(inst, cipher=str(dyer_copy), seed=3)
    dyer_copy.unlink()  # from now on only a kept context can still run
    inst.slave.reset()
    again, _ = duffing_run(inst, cipher=str(dyer_copy), seed=3)
    assert again == first
    inst.slave.reset()  # a new resolution is a restart of the same key
    coarse, _ = duffing_run(inst, 10, cipher=str(dyer_copy), seed=3, resolution=0.01)
    assert coarse == quantized(P, 10, 0.01)
    inst.slave.reset()  # other key parameters need a new key: the backend file is gone
    assert call_fails(inst.init, cipher=str(dyer_copy), seed=3, **{"lambda": 192})
    assert str(dyer_copy) in inst.messages()
    inst.close()


def test_reset_without_seed_makes_a_new_key(built_fmu_dir, dyer_copy):
    inst = Instance(built_fmu_dir / DUFFING)
    duffing_run(inst, 2, cipher=str(dyer_copy))
    dyer_copy.unlink()
    inst.slave.reset()
    assert call_fails(inst.init, cipher=str(dyer_copy))
    inst.close()


def test_two_instances_in_one_process_are_independent(built_fmu_dir):
    a, b = Instance(built_fmu_dir / DUFFING, "a"), Instance(built_fmu_dir / DUFFING, "b")
    pa, pb = dict(P), dict(P, x0=0.4, gamma=0.3)
    a.init(seed=1)
    b.init(cipher="plain", x0=0.4, gamma=0.3)
    got_a, got_b = [], []
    for _ in range(50):
        a.step(0.01)
        b.step(0.01)
        got_a.append(tuple(a.get("x", "v")))
        got_b.append(tuple(b.get("x", "v")))
    assert a.get("maxNoiseBits")[0] > 0 and b.get("maxNoiseBits")[0] == 0
    a.close()
    b.close()
    assert got_a == quantized(pa, 50, 0.005) and got_b == quantized(pb, 50, 0.005)


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
@pytest.mark.parametrize(("name", "cycles", "params"), LEAK_RUNS)
def test_instantiate_free_cycles_leak_nothing(built_fmu_dir, built_lib_dir, repo_root, name, cycles, params):
    md = read_model_description(str(built_fmu_dir / f"{name}.fmu"))
    args = ["--cycles", str(cycles), "--steps", "3", "--h", str(md.defaultExperiment.stepSize)]
    out = valgrind_driver(built_fmu_dir, built_lib_dir, repo_root, name, params, *args)
    assert out.strip() == f'{{"cycles": {cycles}}}'


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
@pytest.mark.parametrize("name", MODELS)
def test_instantiate_returns_null_when_any_of_its_allocations_fails(
    built_fmu_dir, built_lib_dir, repo_root, name
):
    # Each of the first 12 allocations of a life cycle fails in turn; instantiation must return NULL
    # exactly when one of its own allocations failed, and nothing may crash or leak.
    params = {"cipher": "plain"} if name in ENCRYPTED else {}
    args = ["--fail-alloc", "12", "--steps", "2", "--h", "0.02"]
    out = json.loads(valgrind_driver(built_fmu_dir, built_lib_dir, repo_root, name, params, *args))
    n = out["instantiate_allocations"]
    assert n >= 3  # the instance, its name, the variable block, ...
    assert out["null_instances"] == list(range(1, min(n, 12) + 1))


@pytest.mark.parametrize("model", ["DuffingEncrypted", "TeleopControllerEncrypted"])
@pytest.mark.parametrize("params, ok", [({"rhoPrime": 32}, True), ({"rhoPrime": 31}, False),
                                        ({"rho": 2, "rhoPrime": 32}, False),
                                        ({"lambda": 30, "rhoPrime": 29}, False)])
def test_seed_profiles_refuse_keys_below_the_seed_table(built_fmu_dir, model, params, ok):
    inst = Instance(built_fmu_dir / f"{model}.fmu")
    failed = call_fails(inst.init, seed=2, seedProfile=True, **params)
    assert failed != ok
    if not ok:
        assert "must both be >= 31" in inst.messages()
    inst.close()
