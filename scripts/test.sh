#!/usr/bin/env bash
# The whole test suite on a fresh machine: install, build, lint, C tests
# under AddressSanitizer and UBSan, then pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build_fmus.sh --exporter native

echo "== ruff"
.venv/bin/ruff check orchestrator tests benchmarks native_fmus/tools

echo "== C tests (AddressSanitizer + UBSan)"
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=Debug -DENCDYN_SANITIZE=ON >/dev/null
cmake --build build/asan -j"$(nproc)" >build/asan-build.log 2>&1 || { cat build/asan-build.log; exit 1; }
ctest --test-dir build/asan --output-on-failure

echo "== pytest"
.venv/bin/python -m pytest -q "$@"
