#!/usr/bin/env bash
# The lib directory is self-contained: every library has RUNPATH $ORIGIN,
# GMP and libsodium are bundled, and a copy of the directory works with
# LD_LIBRARY_PATH unset.   bundle_test.sh <lib dir> <test_bundle binary>
set -euo pipefail
lib=$1
exe=$2
for f in "$lib"/libcipher.so "$lib"/libcipher_*.so; do
    runpath=$(readelf -d "$f" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')
    if [ "$runpath" != '$ORIGIN' ]; then
        echo "bundle_test: $f has RUNPATH '$runpath', expected '\$ORIGIN'" >&2
        exit 1
    fi
    if readelf -d "$f" | grep -q '(RPATH)'; then
        echo "bundle_test: $f has an old-style RPATH" >&2
        exit 1
    fi
done
for f in libgmp.so.10 libsodium.so.23; do
    [ -f "$lib/$f" ] || { echo "bundle_test: $lib/$f is not bundled" >&2; exit 1; }
done
copy=$(mktemp -d)
trap 'rm -rf "$copy"' EXIT
cp "$lib"/libcipher.so "$lib"/libcipher_*.so "$lib"/libgmp.so.* "$lib"/libsodium.so.* "$copy"/
env -u LD_LIBRARY_PATH -u ENCDYN_CIPHER_PATH "$exe" "$copy"
