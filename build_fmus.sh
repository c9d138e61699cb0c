#!/usr/bin/env bash
# Builds every FMU of the contract into build/fmus/.
#   ./build_fmus.sh [--exporter auto|native|omc] [--out DIR]
# auto (the default) uses OpenModelica when `omc` is on PATH, the native
# exporter otherwise. Both produce the same FMU names and variables.
set -euo pipefail
cd "$(dirname "$0")"
exporter=auto
out=build/fmus
while [ $# -gt 0 ]; do
    case "$1" in
        --exporter) exporter="${2:-}"; shift 2 ;;
        --exporter=*) exporter="${1#*=}"; shift ;;
        --out) out="${2:?--out needs a directory}"; shift 2 ;;
        --out=*) out="${1#*=}"; shift ;;
        -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
        *) echo "build_fmus.sh: unknown argument '$1' (expected --exporter auto|native|omc, --out DIR)" >&2; exit 2 ;;
    esac
done
if [ "$exporter" = auto ]; then
    if command -v omc >/dev/null 2>&1; then exporter=omc; else exporter=native; fi
fi
case "$exporter" in
    native) exec bash scripts/export_native.sh --out "$out" ;;
    omc) exec bash scripts/export_omc.sh --out "$out" ;;
    *) echo "build_fmus.sh: --exporter must be auto, native or omc, not '$exporter'" >&2; exit 2 ;;
esac
