#!/usr/bin/env bash
# The OpenModelica exporter behind `./build_fmus.sh --exporter omc`: builds the
# cipher library (scripts/build.sh), copies it with its bundled libraries into
# modelica/EncDyn/Resources/Library/linux64 and cipher.h into
# Resources/Include, exports every model of EncDyn.FMUs with omc into <out>
# (default build/fmus), adds the cipher backends and bundled libraries to each
# FMU's binaries/linux64 and checks each FMU with fmpy.validation.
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
shopt -s nullglob
# libcipher, its backends, and the GMP and libsodium copies it runs with (never the
# native FMU binaries that may share build/lib).
libs=(build/lib/libcipher*.so build/lib/libgmp*.so* build/lib/libsodium*.so*)
shopt -u nullglob
if [ ! -f build/lib/libcipher.so ]; then
    echo "export_omc.sh: build/lib/libcipher.so is missing after scripts/build.sh" >&2
    exit 1
fi
rm -rf "$libdir"
mkdir -p "$libdir" "$library/Resources/Include"
cp -P "${libs[@]}" "$libdir/"
cp cipher_c/include/cipher.h "$library/Resources/Include/cipher.h"
echo "export_omc.sh: copied ${#libs[@]} libraries to $libdir and cipher.h to $library/Resources/Include"
[ "$resources_only" = 1 ] && exit 0

if ! command -v omc >/dev/null 2>&1; then
    echo "export_omc.sh: omc (OpenModelica) is not on PATH; use --exporter native" >&2
    exit 1
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/encdyn-omc.XXXXXX")
trap 'rm -rf "$work"' EXIT
"$python" -m orchestrator.omc_export --library "$library" --out "$work" --script "$work/export.mos"
# omc prints its own messages; the script exits 1 at the first failed call.
if ! (cd "$work" && omc export.mos) >"$work/omc.log" 2>&1; then
    cat "$work/omc.log" >&2
    echo "export_omc.sh: omc failed (messages above)" >&2
    exit 1
fi

for fmu in "$work"/*.fmu; do
    name=$(basename "$fmu" .fmu)
    unpacked="$work/$name.unpacked"
    mkdir -p "$unpacked"
    (cd "$unpacked" && unzip -q "$fmu")
    bin="$unpacked/binaries/linux64"
    if [ ! -f "$bin/$name.so" ]; then
        echo "export_omc.sh: $name.fmu has no binaries/linux64/$name.so" >&2
        exit 1
    fi
    # The backends are opened by libcipher at run time, so no exporter sees them as
    # dependencies; GMP and libsodium come from build/lib, never from the system.
    cp -P "${libs[@]}" "$bin/"
    if ! readelf -d "$bin/$name.so" | grep -E 'R(UN)?PATH' | grep -q '\$ORIGIN'; then
        echo "export_omc.sh: $name.so has no RUNPATH \$ORIGIN, so it would not find libcipher.so in its" \
             "binaries/linux64 (readelf -d: $(readelf -d "$bin/$name.so" | grep -E 'R(UN)?PATH' || echo none))" >&2
        exit 1
    fi
    rm -f "$fmu"
    (cd "$unpacked" && zip -q -r "$fmu" .)
    "$python" - "$fmu" <<'EOF'
import sys

from fmpy.validation import validate_fmu

problems = validate_fmu(sys.argv[1])
if problems:
    sys.exit(f"{sys.argv[1]}: fmpy.validation: " + "; ".join(problems))
EOF
    cp "$fmu" "$out/$name.fmu"
    echo "export_omc.sh: $out/$name.fmu"
done
