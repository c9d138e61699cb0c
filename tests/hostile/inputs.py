"""Crafted inputs of the hostile corpus, generated into a case's own directory (nothing of
them is committed): graphs, FMUs with a rewritten model description, SSP archives, sweep
specs, result paths that are not regular files, and a shared library whose constructor
leaves a mark (the "evil" backend a data file must never load)."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from encdyn.paths import REPO_ROOT, fmu_dir

EXAMPLES = REPO_ROOT / "examples"
MARK = "evil-constructor-ran"  # the file the evil library's constructor creates in its directory

_EVIL_C = r"""
#include <stdio.h>
__attribute__((constructor)) static void mark(void) {
    FILE *f = fopen("%s", "w");
    if (f) fclose(f);
}
"""


def graph(d: Path, example: str = "duffing_plain", name: str = "g.json",
          edit: Callable[[dict[str, Any]], None] | None = None, stop: float = 0.1) -> Path:
    """A copy of an example graph in d, FMU paths made absolute, a short run, then `edit`."""
    data = json.loads((EXAMPLES / f"{example}.json").read_text())
    for comp in data["components"].values():
        comp["fmu"] = str(fmu_dir() / Path(comp["fmu"]).name)
    data["experiment"]["stop"] = stop
    if edit:
        edit(data)
    path = d / name
    path.write_text(json.dumps(data, indent=1))
    return path


def encrypted(d: Path, **params: Any) -> Path:
    def edit(g: dict[str, Any]) -> None:
        g["components"]["osc"]["parameters"].update(params)

    return graph(d, "duffing_encrypted", edit=edit)


def evil_library(d: Path) -> Path:
    """A shared library that is no backend and whose constructor creates d/MARK."""
    src = d / "evil.c"
    src.write_text(_EVIL_C % (d / MARK))
    lib = d / "libcipher_evil.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(lib), str(src)], check=True)
    return lib


def dyer_copy(d: Path) -> Path:
    """The real dyer backend under another name, outside every FMU and the library directory."""
    lib = d / "libcipher_mine.so"
    with zipfile.ZipFile(fmu_dir() / "DuffingEncrypted.fmu") as z:
        lib.write_bytes(z.read("binaries/linux64/libcipher_dyer.so"))
    return lib


def fmu_with(d: Path, source: str, name: str, edit: Callable[[str], str]) -> Path:
    """A copy of a built FMU whose modelDescription.xml went through `edit`."""
    out = d / name
    with zipfile.ZipFile(fmu_dir() / source) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            zout.writestr(item, data)
    return out


def not_regular(path: Path, kind: str, victim: Path | None = None) -> None:
    """Make `path` a FIFO, directory, symlink (to victim) or character device (/dev/null's)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "dir":
        path.mkdir()
    elif kind == "symlink":
        assert victim is not None
        path.symlink_to(victim)
    elif kind == "device":
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    else:
        raise ValueError(kind)


def can_mknod() -> bool:
    return os.geteuid() == 0


def kind_of(path: Path) -> str:
    mode = os.lstat(path).st_mode
    for test, name in ((stat.S_ISLNK, "symlink"), (stat.S_ISFIFO, "fifo"), (stat.S_ISDIR, "dir"),
                       (stat.S_ISCHR, "device"), (stat.S_ISREG, "file"), (stat.S_ISSOCK, "socket")):
        if test(mode):
            return name
    return "other"


def rewrite_zip_member(archive: Path, member: str, edit: Callable[[str], str]) -> None:
    """Rewrite one text member of a zip archive in place."""
    with zipfile.ZipFile(archive) as zin:
        items = [(i, zin.read(i)) for i in zin.infolist()]
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as zout:
        for item, data in items:
            zout.writestr(item, edit(data.decode()).encode() if item.filename == member else data)


_FULL_DISK_C = r"""
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
/* fsync fails with ENOSPC on files whose name contains MATCH, as on a full disk. */
int fsync(int fd) {
    char link[64], target[4096];
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    ssize_t n = readlink(link, target, sizeof target - 1);
    if (n > 0) {
        target[n] = '\0';
        if (strstr(target, "MATCH")) { errno = ENOSPC; return -1; }
    }
    int (*real)(int) = (int (*)(int))dlsym(RTLD_NEXT, "fsync");
    return real(fd);
}
"""


def full_disk_shim(d: Path, match: str) -> Path:
    """An LD_PRELOAD library that makes syncing any file named like `match` fail (ENOSPC)."""
    src = d / "full.c"
    src.write_text(_FULL_DISK_C.replace("MATCH", match))
    lib = d / "full.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(lib), str(src), "-ldl"], check=True)
    return lib


def evil_fmu(d: Path, name: str = "Evil.fmu") -> Path:
    """DuffingPlain.fmu whose shared library is the evil one: loading it creates d/MARK."""
    lib = evil_library(d).read_bytes()
    out = d / name
    with zipfile.ZipFile(fmu_dir() / "DuffingPlain.fmu") as zin, zipfile.ZipFile(out, "w") as zout:
        for item in zin.infolist():
            zout.writestr(item, lib if item.filename.endswith(".so") else zin.read(item))
    return out
