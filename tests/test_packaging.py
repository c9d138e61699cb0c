"""The import name is `encdyn`, mapped onto the folder orchestrator/ by pyproject.toml: every
subpackage of the folder must be listed there, or an installed (non-editable) encdyn lacks it."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _folder_packages() -> set[str]:
    source = ROOT / "orchestrator"
    found = {"encdyn"}
    for init in source.rglob("__init__.py"):
        parts = init.parent.relative_to(source).parts
        if parts:
            found.add(".".join(("encdyn", *parts)))
    return found | {"encdyn.schemas"}


def test_every_subpackage_is_listed_under_the_import_name():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert config["package-dir"] == {"encdyn": "orchestrator"}
    assert set(config["packages"]) == _folder_packages()


def test_import_name_is_encdyn_from_outside_the_tree(tmp_path):
    import subprocess
    import sys

    probe = "import encdyn, encdyn.graph, pathlib; print(pathlib.Path(encdyn.__file__).parent.name)"
    done = subprocess.run([sys.executable, "-c", probe], cwd=tmp_path, capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "orchestrator"
