#!/usr/bin/env bash
# The OpenModelica exporter behind `./build_fmus.sh --exporter omc`: builds the
# cipher library (scripts/build.sh), copies it with its bundled libraries into
# modelica/EncDyn/Resources/Library/linux64 and cipher.h into
# Resources/Include, exports every model of EncDyn.FMUs with omc into <out>
# (default build/fmus), adds the cipher backends and bundled libraries to each
# FMU's binaries/linux64 and checks each FMU with fmpy.validation
# (orchestrator/omc_export.py writes the omc script and does the bundling).
#   scripts/export_omc.sh [--out DIR] [--resources-only]
# --resources-only stops after the copy (for simulating in OMEdit).
set -euo pipefail
cd "$(dirname "$0")/.."
out=build/fmus
resources_only=0
while [ $# -gt 0 ]; do
    case "$1" in
        --out) out="${2:?--out needs a directory}"; shift 2 ;;
        --out=*) out="${1#*=}"; shift ;;
        --resources-only) resources_only=1; shift ;;
        *) echo "export_omc.sh: unknown argument '$1' (expected --out DIR, --resources-only)" >&2; exit 2 ;;
    esac
done
python=python3
[ -x .venv/bin/python ] && python=.venv/bin/python
library=modelica/EncDyn
libdir=$library/Resources/Library/linux64

bash scripts/build.sh
# libcipher, its backends, and the GMP and libsodium copies it runs with (never the
# native FMU binaries that may share build/lib).
shopt -s nullglob
libs=(build/lib/libcipher*.so build/lib/libgmp*.so* build/lib/libsodium*.so*)
shopt -u nullglob
if [ ! -f build/lib/libcipher.so ]; then
    echo "export_omc.sh: build/lib/libcipher.so is missing after scripts/build.sh" >&2
    exit 1
fi
rm -rf "$libdir"
mkdir -p "$libdir" "$library/Resources/Include"
cp "${libs[@]}" "$libdir/"
cp cipher_c/include/cipher.h "$library/Resources/Include/cipher.h"
echo "export_omc.sh: copied ${#libs[@]} libraries to $libdir and cipher.h to $library/Resources/Include"
[ "$resources_only" = 1 ] && exit 0

if ! command -v omc >/dev/null 2>&1; then
    echo "export_omc.sh: omc (OpenModelica) is not on PATH; use --exporter native" >&2
    exit 1
fi
mkdir -p "$out"
work=$(mktemp -d "${TMPDIR:-/tmp}/encdyn-omc.XXXXXX")
trap 'rm -rf "$work"' EXIT
"$python" -m encdyn.omc_export script --library "$library" --out "$work" --script "$work/export.mos"
# The script exits 1 at the first failed call, after printing omc's own messages.
if ! (cd "$work" && omc export.mos) >"$work/omc.log" 2>&1; then
    cat "$work/omc.log" >&2
    echo "export_omc.sh: omc failed (its messages above)" >&2
    exit 1
fi
shopt -s nullglob
fmus=("$work"/*.fmu)
shopt -u nullglob
expected=$(grep -c . "$library/FMUs/package.order")
if [ "${#fmus[@]}" -ne "$expected" ]; then
    cat "$work/omc.log" >&2
    echo "export_omc.sh: omc made ${#fmus[@]} FMUs, expected $expected (omc's output above)" >&2
    exit 1
fi
"$python" -m encdyn.omc_export bundle --libs build/lib "${fmus[@]}"
for fmu in "${fmus[@]}"; do
    cp "$fmu" "$out/"
    echo "export_omc.sh: $out/$(basename "$fmu")"
done
