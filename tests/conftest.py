"""Shared fixtures: where the built library and FMUs are. The test command builds them first;
a missing artifact is a failure of that build, so the fixtures fail rather than skip."""

from __future__ import annotations

from pathlib import Path

import pytest
from fmu_support import build_monomials_backend
from sweep_helpers import LOG_ENV, TEST_POINT_FUNCTIONS

from encdyn.paths import REPO_ROOT, fmu_dir, lib_dir
from encdyn.sweep import functions


@pytest.fixture(autouse=True)
def allow_test_point_functions(monkeypatch):
    """The sweep tests' own point functions are code chosen by the person running the tests, as a
    user allows theirs with --allow-point-function; data files still name nothing else."""
    monkeypatch.setenv(functions.ALLOW_ENV, ",".join(TEST_POINT_FUNCTIONS))


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def built_lib_dir() -> Path:
    d = lib_dir()
    if not (d / "libcipher.so").exists():
        pytest.fail(f"{d}/libcipher.so is missing: run ./build_fmus.sh (scripts/test.sh does)")
    return d


@pytest.fixture(scope="session")
def built_fmu_dir() -> Path:
    d = fmu_dir()
    if not any(d.glob("*.fmu")):
        pytest.fail(f"no FMUs in {d}: run ./build_fmus.sh (scripts/test.sh does)")
    return d


@pytest.fixture(scope="session")
def monomials_backend(repo_root, tmp_path_factory) -> Path:
    """The directory of the test backend that counts monomials (tests/backends/monomials.c)."""
    return build_monomials_backend(repo_root, tmp_path_factory.mktemp("backend"))


@pytest.fixture
def sweep_dir(tmp_path, monkeypatch):
    """A directory with an empty graph file, where the fake point function logs its points."""
    (tmp_path / "g.json").write_text("{}")
    monkeypatch.setenv(LOG_ENV, str(tmp_path / "calls.log"))
    return tmp_path
