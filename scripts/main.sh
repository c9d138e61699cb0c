#!/usr/bin/env bash
# The main job on a fresh machine: install, build the cipher library and all
# FMUs, then run the encrypted Duffing example with its plaintext reference.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build_fmus.sh
out=results/duffing_encrypted
.venv/bin/encdyn run examples/duffing_encrypted.json --out "$out" --plot && status=0 || status=$?
echo "main: summary in $out/summary.json, figures in $out/*.png"
exit "$status"
