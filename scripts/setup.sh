#!/usr/bin/env bash
# Installs everything EncDyn needs on a fresh Debian machine, idempotently:
# system packages (compiler, CMake, GMP, libsodium, zlib, valgrind), the Python
# package with its pinned dependencies in .venv at the repository root, and
# Microsoft SEAL 4.1.2 built once into build/deps/seal (scripts/build_seal.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

apt_packages=(build-essential cmake libgmp-dev libsodium-dev zlib1g-dev valgrind zip)
missing=()
for p in "${apt_packages[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing system packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq "${missing[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv"
    python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
# The import name encdyn maps to the folder orchestrator/, which takes setuptools' meta-path
# finder; it always prints a notice about folders named like the package (none is, here).
PYTHONWARNINGS="ignore:Editable installation" .venv/bin/python -m pip install -q -e '.[test]'
bash scripts/build_seal.sh
