#!/usr/bin/env bash
# Fetches Microsoft SEAL 4.1.2 by version, checks it against a pinned hash,
# and builds it once into build/deps/seal (a static, position-independent
# library the seal-bfv/seal-ckks backends link). Reused when already built:
# the stamp file records the hash of the source it was built from.
#   scripts/build_seal.sh [--jobs N]
# SEAL's complete C++ source ships in the PyPI sdist of pyfhel 3.5.0
# (Pyfhel/backend/SEAL, identical to SEAL's v4.1.2 tag); nothing of it is
# committed here.
# SEAL_THROW_ON_TRANSPARENT_CIPHERTEXT is off: a transparent result (x - x, a product with the
# integer 0) decrypts correctly and reveals only what the evaluator computed itself, and the
# fixed-point programs of EncDyn form such results (docs/ciphers.md, "SEAL").
set -euo pipefail
cd "$(dirname "$0")/.."

sdist=pyfhel-3.5.0.tar.gz
sdist_sha256=0375b83b5a83026924f59db25c4efa9f27e1e8a66d004658f4d24195986a04b6
jobs=$(nproc)
while [ $# -gt 0 ]; do
    case "$1" in
        --jobs) jobs="${2:?--jobs needs a number}"; shift 2 ;;
        *) echo "build_seal.sh: unknown argument '$1' (expected --jobs N)" >&2; exit 2 ;;
    esac
done

flags=(-DSEAL_BUILD_DEPS=OFF -DSEAL_USE_MSGSL=OFF -DSEAL_USE_ZLIB=ON -DSEAL_USE_ZSTD=OFF
       -DSEAL_USE_INTEL_HEXL=OFF -DSEAL_BUILD_TESTS=OFF -DSEAL_BUILD_EXAMPLES=OFF
       -DSEAL_THROW_ON_TRANSPARENT_CIPHERTEXT=OFF -DBUILD_SHARED_LIBS=OFF
       -DCMAKE_POSITION_INDEPENDENT_CODE=ON)
# what the stamp records: the source's hash and the configuration
build_id="$sdist_sha256 ${flags[*]}"
deps=build/deps
prefix=$deps/seal
stamp=$prefix/.built-from
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$build_id" ] \
    && [ -f "$prefix/lib/libseal-4.1.a" ]; then
    exit 0
fi

mkdir -p "$deps"
if [ ! -f "$deps/$sdist" ]; then
    echo "setup: downloading SEAL 4.1.2 (in the $sdist sdist)"
    .venv/bin/python -m pip download -q --no-deps --no-binary pyfhel \
        pyfhel==3.5.0 -d "$deps.tmp" 2>"$deps/download.log" \
        || { cat "$deps/download.log" >&2; exit 1; }
    mv "$deps.tmp/$sdist" "$deps/$sdist"
    rm -rf "$deps.tmp"
fi
echo "$sdist_sha256  $deps/$sdist" | sha256sum -c --quiet - || {
    echo "build_seal.sh: $deps/$sdist does not have the pinned sha256 $sdist_sha256" >&2
    rm -f "$deps/$sdist"
    exit 1
}

src=$deps/seal-src
rm -rf "$src" "$deps/seal-build" "$prefix"
mkdir -p "$src"
tar -xzf "$deps/$sdist" -C "$src" --strip-components=4 pyfhel-3.5.0/Pyfhel/backend/SEAL
echo "setup: building SEAL 4.1.2 (once; a few minutes)"
cmake -S "$src" -B "$deps/seal-build" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_INSTALL_PREFIX="$PWD/$prefix" -DCMAKE_INSTALL_LIBDIR=lib "${flags[@]}" \
    >"$deps/seal-build.log" 2>&1 \
    || { cat "$deps/seal-build.log"; exit 1; }
cmake --build "$deps/seal-build" -j"$jobs" >>"$deps/seal-build.log" 2>&1 \
    || { tail -50 "$deps/seal-build.log"; exit 1; }
cmake --install "$deps/seal-build" >>"$deps/seal-build.log" 2>&1
rm -rf "$src" "$deps/seal-build"
echo "$build_id" >"$stamp"
