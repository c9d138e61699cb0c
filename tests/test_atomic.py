"""Result files written through encdyn.atomic: whole or not at all, with the permissions a
plain open() would give them under the process umask."""

from __future__ import annotations

import os
import stat

import pytest

from encdyn import atomic


@pytest.fixture
def keep_umask():
    old = os.umask(0o022)
    yield
    os.umask(old)


@pytest.mark.parametrize(("mask", "mode"), [(0o022, 0o644), (0o002, 0o664), (0o077, 0o600)])
@pytest.mark.usefixtures("keep_umask")
def test_a_result_file_gets_the_mode_of_the_umask(tmp_path, mask, mode):
    # mkstemp's 0600 made every summary.json, results.csv and figure unreadable to the group
    os.umask(mask)
    path = tmp_path / "sub" / "summary.json"
    atomic.write_text(path, "{}\n")
    assert stat.S_IMODE(path.stat().st_mode) == mode
    assert path.read_text() == "{}\n" and [p.name for p in path.parent.iterdir()] == ["summary.json"]
