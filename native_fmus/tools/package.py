#!/usr/bin/env python3
"""Package every native FMU built in BUILD/native_fmus/<Model>/ into OUT/<Model>.fmu (FMI 2.0)
and its FMI 3.0 twin built in BUILD/native_fmus_fmi3/<Model>/ into OUT/<Model>_fmi3.fmu:
modelDescription.xml, binaries/<platform>/<Model>.so, documentation/index.html and, for an
encrypted model, the cipher library, every backend and the bundled GMP/libsodium from
BUILD/lib (all with RUNPATH $ORIGIN, so the FMU runs where EncDyn is not installed).

    package.py BUILD OUT

Each FMU is written to a temporary file and renamed, with fixed timestamps, so a rerun
produces identical files and an interrupted run leaves no half-written FMU.
"""

from __future__ import annotations

import os
import sys
import zipfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gen_model import DescriptionError, load

NATIVE = Path(__file__).resolve().parent.parent
CIPHER_LIBS = ("libcipher.so", "libcipher_*.so", "libgmp.so.*", "libsodium.so.*")
STAMP = (1980, 1, 1, 0, 0, 0)
# Where each FMI version's build lands, its FMU's file suffix and its binaries folder (FMI 3.0
# names platforms as architecture-os tuples).
VERSIONS = {2: ("native_fmus", "", "linux64"), 3: ("native_fmus_fmi3", "_fmi3", "x86_64-linux")}


def add(zf: zipfile.ZipFile, src: Path, arcname: str) -> None:
    info = zipfile.ZipInfo(arcname, STAMP)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = (0o755 if arcname.endswith(".so") or ".so." in arcname else 0o644) << 16
    zf.writestr(info, src.read_bytes())


def package(model_json: Path, build: Path, out: Path, fmi: int) -> str:
    model = load(model_json)
    name = model["name"]
    folder, suffix, platform = VERSIONS[fmi]
    made = build / folder / name
    files = {
        "modelDescription.xml": made / "modelDescription.xml",
        f"binaries/{platform}/{name}.so": made / f"{name}.so",
        "documentation/index.html": made / "index.html",
    }
    if "cipher" in model or "split" in model:
        libs = sorted({p for pattern in CIPHER_LIBS for p in (build / "lib").glob(pattern)})
        backends = [p for p in libs if p.name.startswith("libcipher_")]
        if not (build / "lib" / "libcipher.so").exists() or not backends:
            raise FileNotFoundError(f"{build / 'lib'}: libcipher.so and its backends are needed by {name}")
        files.update({f"binaries/{platform}/{p.name}": p for p in libs})
    missing = [str(p) for p in files.values() if not p.exists()]
    if missing:
        raise FileNotFoundError(f"{name}: not built: {', '.join(missing)}")
    target = out / f"{name}{suffix}.fmu"
    tmp = out / f".{name}{suffix}.fmu.tmp"
    with zipfile.ZipFile(tmp, "w") as zf:
        for arcname, src in files.items():
            add(zf, src, arcname)
    os.replace(tmp, target)
    return f"{target} ({len(files)} files)"


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    build, out = Path(argv[0]), Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    models = sorted(NATIVE.glob("*/model.json"))
    try:
        for m in models:
            for fmi in VERSIONS:
                print(f"export_native: built {package(m, build, out, fmi)}")
    except (DescriptionError, OSError) as e:
        print(f"export_native: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
