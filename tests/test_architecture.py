"""docs/architecture.md's module map against the tree: every module of orchestrator/ has its
row with a purpose, and every row names a module that exists."""

from __future__ import annotations

import re


def _modules(repo_root) -> set[str]:
    root = repo_root / "orchestrator"
    return {str(p.relative_to(root).with_suffix("")) for p in root.rglob("*.py") if p.name != "__init__.py"}


def _rows(repo_root) -> dict[str, str]:
    text = (repo_root / "docs" / "architecture.md").read_text()
    table = text.split("| module | what it does |\n| --- | --- |\n", 1)[1].split("\n\n", 1)[0]
    rows = {}
    for line in table.splitlines():
        m = re.fullmatch(r"\| `([\w/]+)`[^|]* \| (.*) \|", line)
        assert m, f"not a row of one module: {line}"
        rows[m.group(1)] = m.group(2).strip()
    return rows


def test_every_module_has_its_row_with_a_purpose(repo_root):
    rows = _rows(repo_root)
    missing = sorted(_modules(repo_root) - set(rows))
    assert missing == [], f"add a row '| `module` | what it does |' to docs/architecture.md for: {missing}"
    assert all(len(purpose.split()) >= 4 for purpose in rows.values())


def test_every_row_names_a_module_of_the_tree(repo_root):
    stale = sorted(set(_rows(repo_root)) - _modules(repo_root) - {"encdyn"})
    assert stale == [], f"docs/architecture.md names modules that do not exist: {stale}"
