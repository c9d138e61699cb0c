"""Result files are written to a temporary name and renamed, so no reader (and no killed
run) ever sees a half-written file.

A result path is only ever a regular file or nothing: a device, FIFO, directory or symlink
there is a UserError naming it (renaming over /dev/full as root would replace the device).
A write that fails (disk full, quota, I/O error) is a WriteError naming the OSError; a
group of files written together (write_all) is then left as it was: no half pair."""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from collections.abc import Mapping
from pathlib import Path

from encdyn.errors import UserError

_KINDS = ((stat.S_ISLNK, "a symlink"), (stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


class WriteError(Exception):
    """Writing a result file failed for a reason of the system (the OSError), not of the input:
    the CLI prints it and exits 1."""


def check_target(path: Path, label: str = "") -> None:
    """Refuse, before any work, a result path that exists and is not a regular file.
    `label` names where the path came from (an option such as "--out"), for the message."""
    path = Path(path)
    mode = mode_of(path, label)
    if mode is None or stat.S_ISREG(mode):
        return
    kind = next((name for test, name in _KINDS if test(mode)), "not a regular file")
    prefix = f"{label} {path}" if label else str(path)
    raise UserError(f"{prefix}: is {kind} (expected a regular file, or no file, to write a result to)")


def mode_of(path: Path, label: str = "") -> int | None:
    """The file type and mode of path itself (a symlink is not followed), None when nothing is there."""
    try:
        return os.lstat(path).st_mode
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise UserError(f"{label + ' ' if label else ''}{path}: cannot check it: {exc.strerror}") from None


def _umask() -> int:
    """The process umask, read without setting it (os.umask always sets, racing other threads)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _stage(path: Path, data: bytes) -> Path:
    """Write data to a temporary file beside path, synced; return its name."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp makes the file 0600; a result file gets the mode open() would give it
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return Path(tmp)


def write_all(files: Mapping[Path, bytes]) -> None:
    """Write several files as one: every one is staged before any is renamed into place, so a
    failure (a WriteError) leaves all of them as they were."""
    paths = [Path(p) for p in files]
    for path in paths:
        check_target(path)
    staged: list[Path] = []
    path = paths[0]
    try:
        for path, data in zip(paths, files.values(), strict=True):
            path.parent.mkdir(parents=True, exist_ok=True)
            staged.append(_stage(path, data))
        for path in paths:
            check_target(path)  # again: something may have appeared there meanwhile
        for tmp, path in zip(staged, paths, strict=True):
            os.replace(tmp, path)
    except OSError as exc:
        name = errno.errorcode.get(exc.errno or 0, type(exc).__name__)
        raise WriteError(f"cannot write {path}: {exc.strerror or exc} ({name})") from exc
    finally:
        for tmp in staged:
            tmp.unlink(missing_ok=True)


def write_bytes(path: Path, data: bytes) -> None:
    write_all({Path(path): data})


def write_text(path: Path, text: str) -> None:
    write_bytes(path, text.encode("utf-8"))


def copy_file(src: Path, dst: Path) -> None:
    """Copy a file's bytes to a result path, atomically."""
    write_bytes(dst, Path(src).read_bytes())


def write_new(path: Path, text: str, mode: int) -> None:
    """Write text to path atomically (a temporary file linked into place) with the given mode
    from its creation; FileExistsError if path exists: a key file is never overwritten."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, mode)
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.link(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
