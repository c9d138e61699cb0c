"""A matplotlib figure saved as a PNG result file: rendered in memory, then written atomically
(encdyn.atomic), so a figure path is never a half-written file, nor a FIFO or symlink
matplotlib would have followed."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from encdyn import atomic


def save_png(fig: Any, path: Path, **savefig: Any) -> Path:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", **savefig)
    atomic.write_bytes(path, buf.getvalue())
    return path
