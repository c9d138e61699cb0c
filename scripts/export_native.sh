#!/usr/bin/env bash
# The native exporter behind `./build_fmus.sh --exporter native`: builds the
# cipher library and the native FMU binaries (scripts/build.sh), then packages
# every model of native_fmus/ into <out>/<Model>.fmu (default build/fmus).
#   scripts/export_native.sh [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out=build/fmus
while [ $# -gt 0 ]; do
    case "$1" in
        --out) out="${2:?--out needs a directory}"; shift 2 ;;
        --out=*) out="${1#*=}"; shift ;;
        *) echo "export_native.sh: unknown argument '$1' (expected --out DIR)" >&2; exit 2 ;;
    esac
done
python=python3
[ -x .venv/bin/python ] && python=.venv/bin/python
bash scripts/build.sh
"$python" native_fmus/tools/package.py build "$out"
