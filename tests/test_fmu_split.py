"""The split-key FMUs (key holders and keyless evaluators): FMI validation, variables as in
docs/fmu_contract.md, trajectories equal to the monolithic FMUs' value for value (dyer and
plain), the key file against the seed-derived key, refusals named, life cycles free of leaks
under valgrind, and the evaluators' annotated degree, scale and terms against what they compute."""

from __future__ import annotations

import csv
import json
import re
import shutil
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from fmu_helpers import SPLIT_EVALUATORS, SPLIT_MODELS
from fmu_support import Instance, monomials, valgrind_driver

from encdyn.annotation import read_annotation
from encdyn.cipher import Context
from encdyn.cli import main
from encdyn.runner import run_graph

DUFFING_CT = ["cx", "cv", "cx3", "ccos", "cv3", "cx2", "cTs", "cGamma", "cNegDelta", "cNegAlpha", "cNegBeta"]
LOCAL_CT = ["cxm", "cvm", "cam", "csm", "cgm", "ckp", "ckd", "cfm"]
REMOTE_CT = ["cxs", "cvs", "cas", "css", "cgs", "cfs"]
# The monolithic examples' keys: Duffing at the paper's lambda = 256, rho' = 36; teleoperation 128, 32.
KEYS = {"duffing": (256, 36), "teleop": (128, 32)}
CRITERIA = {"error_percent": 100.0, "cycle_time_us": 1e9}


@pytest.mark.parametrize("name", SPLIT_MODELS)
def test_validates(built_fmu_dir, name):
    assert validate_fmu(str(built_fmu_dir / f"{name}.fmu")) == []


def contract_rows(repo_root: Path) -> dict[str, dict[str, set[str]]]:
    """docs/fmu_contract.md's table of split-key models: `name[]` is a ciphertext array; every
    backticked group of a cell counts ("+ cipher parameters" and "+ diagnostics" are left out)."""
    text = (repo_root / "docs" / "fmu_contract.md").read_text()
    rows = {}
    for line in text.split("\n## Split-key models\n", 1)[1].split("\n#", 1)[0].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and cells[0].strip("`") in SPLIT_MODELS:
            # the outputs cell may end "; calculated parameters `...`": those of that causality
            outputs, _, calculated = cells[4].partition("calculated parameters")
            sets = [{n for group in re.findall(r"`([^`]+)`", c) for n in group.split()}
                    for c in (*cells[2:4], outputs, calculated)]
            kinds = ("parameter", "input", "output", "calculatedParameter")
            rows[cells[0].strip("`")] = dict(zip(kinds, sets, strict=True))
    return rows


@pytest.mark.parametrize("name", SPLIT_MODELS)
def test_variables_are_the_contract(built_fmu_dir, repo_root, name):
    md = read_model_description(str(built_fmu_dir / f"{name}.fmu"))
    arrays: dict[str, int] = {}
    for v in md.modelVariables:
        m = re.fullmatch(r"(\w+)\[(\d+)\]", v.name)
        if m:
            assert v.type == "Integer"
            arrays[m.group(1)] = max(arrays.get(m.group(1), 0), int(m.group(2)))
    assert len(set(arrays.values())) == 1  # one wire length per model
    plain = {"cipher", "lambda", "rho", "rhoPrime", "resolution", "seed", "diagnose"}
    plain |= {"overflowPlaintext", "overflowNoise", "overflowEvents", "maxPlaintextBits", "maxNoiseBits",
              "unclassifiedDecryptions"}
    rows = contract_rows(repo_root)
    if name not in rows:
        pytest.fail(f"{name}: no row in the Split-key models table of docs/fmu_contract.md (run python3 "
                    "native_fmus/tools/contract_table.py docs/fmu_contract.md native_fmus/*/model.json)")
    for causality, names in rows[name].items():
        got = {re.sub(r"\[\d+\]$", "[]", v.name) for v in md.modelVariables if v.causality == causality}
        assert got - plain == names, causality
    assert md.coSimulation.canGetAndSetFMUstate is False


@pytest.fixture(scope="module")
def keys(tmp_path_factory, built_lib_dir):
    """Public (and secret) files of the examples' seed-1 keys, per system and scheme."""
    d = tmp_path_factory.mktemp("splitkeys")
    out = {}
    for system, (lam, rp) in KEYS.items():
        for scheme in ("dyer", "plain"):
            key = d / f"{system}-{scheme}.key"
            args = ["--lambda", str(lam), "--rho", "1", "--rho-prime", str(rp), "--seed", "1"]
            args += ["--out", str(key)]
            assert main(["cipher", "keygen", "--scheme", scheme, *args]) == 0
            out[system, scheme] = key
    return out


def run(tmp_path: Path, name: str, graph: dict) -> list[dict[str, str]]:
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(graph))
    assert main(["run", str(path), "--out", str(tmp_path / name)]) == 0
    with open(tmp_path / name / "results.csv") as f:
        return list(csv.DictReader(f))


def key_params(system: str, scheme: str, **extra: object) -> dict[str, object]:
    lam, rp = KEYS[system]
    return {"cipher": scheme, "lambda": lam, "rho": 1, "rhoPrime": rp, "resolution": 0.005, "seed": 1} | extra


def duffing_split(fmus: Path, pub: Path, sensor: dict, stop: float = 20.0) -> dict:
    conns = [{"from": f"sensor.{n}", "to": f"cloud.{n}"} for n in DUFFING_CT]
    conns += [{"from": f"cloud.{n}", "to": f"sensor.{n}"} for n in ("cxNext", "cvNext")]
    return {
        "components": {
            "sensor": {"fmu": str(fmus / "DuffingSensor.fmu"), "parameters": sensor},
            "cloud": {"fmu": str(fmus / "DuffingCloudUpdate.fmu"), "parameters": {"publicFile": str(pub)}},
        },
        "connections": conns,
        "experiment": {"start": 0.0, "stop": stop, "step": 0.01, "algorithm": "gauss-seidel"},
        "record": ["sensor.x", "sensor.v", "sensor.keyId", "cloud.keyId", "cloud.refusedCalls"],
        "criteria": CRITERIA,
    }


def duffing_mono(fmus: Path, params: dict, stop: float = 20.0) -> dict:
    return {
        "components": {"osc": {"fmu": str(fmus / "DuffingEncrypted.fmu"), "parameters": params}},
        "connections": [],
        "experiment": {"start": 0.0, "stop": stop, "step": 0.01, "algorithm": "jacobi"},
        "record": ["osc.x", "osc.v"],
        "criteria": CRITERIA,
    }


def key_id32(pub: Path) -> int:
    hexid = next(line.split()[1] for line in pub.read_text().splitlines() if line.startswith("key_id "))
    u = int(hexid[:8], 16)
    return u - (1 << 32) if u >= 1 << 31 else u


@pytest.mark.parametrize("scheme", ["dyer", "plain"])
def test_duffing_split_equals_monolithic(tmp_path, built_fmu_dir, keys, scheme):
    pub = keys["duffing", scheme].with_name(keys["duffing", scheme].name + ".pub")
    split = run(tmp_path, "split", duffing_split(built_fmu_dir, pub, key_params("duffing", scheme)))
    mono = run(tmp_path, "mono", duffing_mono(built_fmu_dir, key_params("duffing", scheme)))
    assert len(split) == len(mono) == 2001
    for s, m in zip(split, mono, strict=True):
        assert (s["sensor.x"], s["sensor.v"]) == (m["osc.x"], m["osc.v"]), s["time"]
    # the trajectory moves (an all-zero one would compare equal too)
    assert len({r["osc.x"] for r in mono}) > 1000
    ids = {(float(r["sensor.keyId"]), float(r["cloud.keyId"])) for r in split}
    assert ids == {(key_id32(pub), key_id32(pub))}
    assert {float(r["cloud.refusedCalls"]) for r in split} == {0}


def teleop_split(fmus: Path, pub: Path, holder: dict) -> dict:
    example = json.loads((Path(__file__).parents[1] / "examples" / "teleop_encrypted.json").read_text())
    comps = {
        p: {"fmu": str(fmus / f"Teleop{side}Plant.fmu"), "parameters": example["components"][p]["parameters"]}
        for p, side in (("local", "Local"), ("remote", "Remote"))
    }
    comps["lk"] = {"fmu": str(fmus / "TeleopKeyHolderLocal.fmu"), "parameters": holder}
    comps["rk"] = {"fmu": str(fmus / "TeleopKeyHolderRemote.fmu"), "parameters": holder}
    comps["cloud"] = {"fmu": str(fmus / "TeleopControllerCloud.fmu"), "parameters": {"publicFile": str(pub)}}
    conns = []
    for plant, k, s in (("local", "lk", "m"), ("remote", "rk", "s")):
        conns += [{"from": f"{plant}.{q}", "to": f"{k}.{q}{s}"} for q in "xva"]
        conns += [{"from": f"{k}.tau", "to": f"{plant}.tau"}, {"from": f"cloud.ctau_{s}", "to": f"{k}.ctau"}]
    conns += [{"from": f"lk.{n}", "to": f"cloud.{n}"} for n in LOCAL_CT]
    conns += [{"from": f"rk.{n}", "to": f"cloud.{n}"} for n in REMOTE_CT]
    return {
        "components": comps,
        "connections": conns,
        "experiment": dict(example["experiment"], algorithm="gauss-seidel"),
        "record": ["local.x", "remote.x", "lk.tau", "rk.tau"],
        "criteria": CRITERIA,
    }


@pytest.mark.parametrize("scheme", ["dyer", "plain"])
def test_teleop_split_equals_monolithic(tmp_path, built_fmu_dir, repo_root, keys, scheme):
    pub = keys["teleop", scheme].with_name(keys["teleop", scheme].name + ".pub")
    split = run(tmp_path, "split", teleop_split(built_fmu_dir, pub, key_params("teleop", scheme)))
    mono_graph = json.loads((repo_root / "examples" / "teleop_encrypted.json").read_text())
    for comp in mono_graph["components"].values():
        comp["fmu"] = str(built_fmu_dir / Path(comp["fmu"]).name)
    mono_graph["components"]["controller"]["parameters"].update(cipher=scheme)
    mono_graph.pop("reference", None)
    mono_graph["record"] = ["local.x", "remote.x", "controller.tau_m", "controller.tau_s"]
    mono_graph["criteria"] = CRITERIA
    mono = run(tmp_path, "mono", mono_graph)
    assert len(split) == len(mono) > 100
    for s, m in zip(split, mono, strict=True):
        got = (s["local.x"], s["remote.x"], s["lk.tau"], s["rk.tau"])
        assert got == (m["local.x"], m["remote.x"], m["controller.tau_m"], m["controller.tau_s"]), s["time"]
    assert len({r["controller.tau_m"] for r in mono}) > 100


def test_an_overflow_is_found_by_the_key_holder_as_by_the_monolithic_fmu(tmp_path, built_fmu_dir):
    # nu = 20: v at scale 3 (about 8e6 v) passes kappa/2 within the first steps. A plaintext overflow
    # depends on the plaintexts only, so both find it at the same step, and (Dec gives m mod kappa)
    # the trajectories stay equal past it.
    key = tmp_path / "small.key"
    args = ["--lambda", "128", "--rho", "1", "--rho-prime", "21", "--seed", "1", "--out", str(key)]
    assert main(["cipher", "keygen", "--scheme", "dyer", *args]) == 0
    params = key_params("duffing", "dyer", **{"lambda": 128, "rhoPrime": 21})
    # the key holder diagnoses only when told (its default: no shadow to the evaluator)
    split_graph = duffing_split(built_fmu_dir, key.with_name("small.key.pub"), params | {"diagnose": True},
                                stop=2.0)
    split_graph["record"] += ["sensor.overflowPlaintext", "sensor.overflowNoise"]
    mono_graph = duffing_mono(built_fmu_dir, params, stop=2.0)
    mono_graph["record"] += ["osc.overflowPlaintext", "osc.overflowNoise"]
    for name, graph in (("split", split_graph), ("mono", mono_graph)):
        (tmp_path / f"{name}.json").write_text(json.dumps(graph))
        assert main(["run", str(tmp_path / f"{name}.json"), "--out", str(tmp_path / name)]) == 1
    rows = {}
    for name, comp in (("split", "sensor"), ("mono", "osc")):
        with open(tmp_path / name / "results.csv") as f:
            rows[name] = [(r[f"{comp}.x"], r[f"{comp}.v"], r[f"{comp}.overflowPlaintext"],
                           r[f"{comp}.overflowNoise"]) for r in csv.DictReader(f)]
    assert rows["split"] == rows["mono"]
    assert float(rows["mono"][-1][2]) > 0 and float(rows["mono"][-1][3]) == 0
    for name in ("split", "mono"):
        summary = json.loads((tmp_path / name / "summary.json").read_text())
        assert summary["failure"] == "plaintext_overflow"


def test_key_file_holds_the_seed_key(tmp_path, built_fmu_dir, keys):
    key = keys["duffing", "dyer"]
    pub = key.with_name(key.name + ".pub")
    seeded_graph = duffing_split(built_fmu_dir, pub, key_params("duffing", "dyer"), stop=1.0)
    seeded = run(tmp_path, "seeded", seeded_graph)
    filed = key_params("duffing", "dyer", keyFile=str(key), seed=-1)
    from_file = run(tmp_path, "file", duffing_split(built_fmu_dir, pub, filed, stop=1.0))
    assert [(r["sensor.x"], r["sensor.keyId"]) for r in from_file] == [
        (r["sensor.x"], r["sensor.keyId"]) for r in seeded
    ]


def failure(tmp_path: Path, graph: dict, capsys) -> str:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(graph))
    assert main(["run", str(path), "--out", str(tmp_path / "bad")]) != 0
    captured = capsys.readouterr()
    return captured.out + captured.err + (tmp_path / "bad" / "summary.json").read_text()


def test_refusals_are_named(tmp_path, built_fmu_dir, keys, capsys):
    key = keys["duffing", "dyer"]
    pub = key.with_name(key.name + ".pub")
    params = key_params("duffing", "dyer")
    # the evaluator given the secret file
    msg = failure(tmp_path, duffing_split(built_fmu_dir, key, params, stop=0.1), capsys)
    assert "publicFile" in msg and "only the public file" in msg
    # a key file whose resolution is not the FMU's
    bad = key_params("duffing", "dyer", keyFile=str(key), resolution=0.01)
    msg = failure(tmp_path, duffing_split(built_fmu_dir, pub, bad, stop=0.1), capsys)
    assert "keyFile" in msg and "resolution" in msg
    # ciphertexts of another key (seed 2) reach the evaluator: refused naming the input
    msg = failure(tmp_path, duffing_split(built_fmu_dir, pub, dict(params, seed=2), stop=0.1), capsys)
    assert "foreign key fingerprint" in msg and "cx" in msg


def test_no_shadow_without_diagnosis(tmp_path, built_fmu_dir, keys):
    key = keys["duffing", "dyer"]
    params = key_params("duffing", "dyer", diagnose=False)
    graph = duffing_split(built_fmu_dir, key.with_name(key.name + ".pub"), params, stop=0.5)
    graph["record"] += [f"cloud.cx[{i}]" for i in range(1, 64)]
    rows = run(tmp_path, "nodiag", graph)
    summary = json.loads((tmp_path / "nodiag" / "summary.json").read_text())
    assert summary["diagnostic_ciphertexts"] is False
    for r in rows[1:]:
        limbs = [int(float(r[f"cloud.cx[{i}]"])) for i in range(1, 64)]
        assert limbs[3] & 0xFF == 0  # no flag
        assert limbs[4 + limbs[2]:] == [0] * (63 - 4 - limbs[2])  # c mod N, then nothing


SMALL_KEY = {"lambda": 64, "rhoPrime": 16, "seed": 1}  # key generation at each cycle stays fast


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
@pytest.mark.parametrize(
    ("name", "params", "cycles", "steps"),
    [
        ("DuffingSensor", SMALL_KEY, 10, "0"),
        ("DuffingSensor", {"keyFile": "KEY", "seed": -1}, 3, "0"),
        ("TeleopKeyHolderLocal", SMALL_KEY, 10, "0"),
        ("TeleopKeyHolderRemote", {"keyFile": "TKEY", "seed": -1}, 3, "0"),
        ("DuffingCloudUpdate", {"publicFile": "PUB"}, 10, "3"),
        ("TeleopControllerCloud", {"publicFile": "TPUB"}, 10, "3"),
    ],
)
def test_life_cycles_leak_nothing(built_fmu_dir, built_lib_dir, repo_root, keys, name, params, cycles, steps):
    # A key holder alone cannot step (nothing to decrypt), an evaluator alone steps on empty inputs.
    files = {"KEY": keys["duffing", "dyer"], "TKEY": keys["teleop", "dyer"]}
    files |= {"PUB": files["KEY"].with_name(files["KEY"].name + ".pub"),
              "TPUB": files["TKEY"].with_name(files["TKEY"].name + ".pub")}
    params = {k: str(files.get(v, v)) if isinstance(v, str) else v for k, v in params.items()}
    md = read_model_description(str(built_fmu_dir / f"{name}.fmu"))
    args = ["--cycles", str(cycles), "--steps", steps, "--h", str(md.defaultExperiment.stepSize)]
    out = valgrind_driver(built_fmu_dir, built_lib_dir, repo_root, name, params, *args)
    assert out.strip() == f'{{"cycles": {cycles}}}'


@pytest.mark.parametrize("system", ["duffing", "teleop"])
def test_a_key_holder_refuses_a_step_of_several_sample_times(tmp_path, built_fmu_dir, keys, system):
    # each update needs a round trip through the evaluator; the teleop key holders accepted h = 2 Ts
    # and silently made one update where the monolithic controller makes two
    pub = keys[system, "dyer"].with_name(keys[system, "dyer"].name + ".pub")
    params = key_params(system, "dyer")
    if system == "duffing":
        graph, holder, ts = duffing_split(built_fmu_dir, pub, params, stop=0.1), "sensor", 0.01
    else:
        graph, holder, ts = teleop_split(built_fmu_dir, pub, params), "lk", params.get("Ts", 0.004)
        graph["experiment"]["stop"] = 0.096
    graph["experiment"]["step"] = 2 * ts
    path = tmp_path / "g.json"
    path.write_text(json.dumps(graph))
    result = run_graph(path)
    assert result.summary["failure"] == "fmu_error" and result.summary["steps_done"] == 0
    message = result.summary["message"]
    assert f"'{holder}'" in message and "is 2 sample times" in message and "h must equal Ts" in message


def _ciphertexts(inst: Instance, causality: str) -> set[str]:
    """The ciphertext variables (Integer arrays name[1] .. name[n]) of this causality."""
    return {m.group(1) for n, v in inst.vars.items()
            if v.causality == causality and (m := re.fullmatch(r"(\w+)\[\d+\]", n))}


def _wire(inst: Instance, name: str) -> list[str]:
    n = sum(1 for v in inst.vars if re.fullmatch(rf"{name}\[\d+\]", v))
    return [f"{name}[{i}]" for i in range(1, n + 1)]


@pytest.mark.parametrize("evaluator", SPLIT_EVALUATORS)
def test_annotated_degree_scale_and_terms_are_what_the_evaluator_computes(
        tmp_path, built_fmu_dir, built_lib_dir, monomials_backend, monkeypatch, evaluator):
    """One update of the evaluator from exactly the ciphertexts its key holders send, at the
    scales they encrypt them with, all under the monomials backend (tests/backends/monomials.c):
    each output ciphertext carries its scale in its header and decrypts to its polynomial at
    256, whose digits give degree and terms. Nothing of it comes from model.json."""
    monkeypatch.setenv("ENCDYN_CIPHER_PATH", str(monomials_backend))
    key, pub = tmp_path / "monomials.key", tmp_path / "monomials.key.pub"
    ctx = Context("monomials", resolution=0.005, seed=1, diagnose=False, expose_key=True)
    key.write_text(ctx.key_text(secret=True))
    key.chmod(0o600)
    pub.write_text(ctx.key_text())
    cloud = Instance(built_fmu_dir / f"{evaluator}.fmu", "cloud")
    try:
        # its ciphertext inputs, and the ciphertext parameters (the teleoperation's gains) that its
        # key holders compute as calculated parameters: all set before it initializes
        wanted, steps, given = _ciphertexts(cloud, "input") | _ciphertexts(cloud, "parameter"), set(), {}
        for name in SPLIT_MODELS:  # the key holders whose ciphertexts it takes
            holder = Instance(built_fmu_dir / f"{name}.fmu", name)
            try:
                sent = (_ciphertexts(holder, "output") | _ciphertexts(holder, "calculatedParameter")) & wanted
                if sent:  # a key holder sends its first ciphertexts at fmi2ExitInitializationMode
                    holder.init(cipher="monomials", resolution=0.005, keyFile=str(key), diagnose=False)
                    for c in sent:
                        given.update(zip(_wire(cloud, c), holder.get(*_wire(holder, c)), strict=True))
                    wanted -= sent
                    steps.add(holder.get("Ts")[0])
            finally:
                holder.close()
        assert not wanted and len(steps) == 1
        cloud.init(publicFile=str(pub), **given)
        cloud.step(steps.pop())
        measured = {}
        for c in _ciphertexts(cloud, "output"):
            ct = ctx.unpack(cloud.get(*_wire(cloud, c)))
            degree, terms = monomials(ct.decrypt_integer()[0])
            measured[c] = (degree, ct.scale, terms)
    finally:
        cloud.close()
        ctx.close()
    annotated = read_annotation(built_fmu_dir / f"{evaluator}.fmu").outputs
    assert measured == {o.name: (o.degree, o.scale, o.terms) for o in annotated}
