#!/usr/bin/env bash
# Configures and builds the C code (cipher library, backends, native FMU
# binaries) into build/. Serialised with a lock so concurrent callers never
# race in one build tree. Extra arguments go to CMake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build
exec 9>build/.lock
flock 9
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >build/cmake-configure.log
cmake --build build -j"$(nproc)" >build/cmake-build.log 2>&1 || { cat build/cmake-build.log; exit 1; }
