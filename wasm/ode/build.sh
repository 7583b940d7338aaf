#!/usr/bin/env bash
# Builds ODE 0.16.2, the authors' engine, for WebAssembly with emscripten, and
# the oracle (../oracle/ode-oracle.c, json.c and ../kernel.c) linked against it
# as a Node program: the feasibility step towards ODE as an evolution engine
# (docs/oracle.md, "ODE in WebAssembly"). ODE's source is Debian's tarball of
# the same release as libode-dev, fetched from the Debian archive and checked
# against its SHA-256; nothing of it is kept in the repository.
# Needs emcc, emcmake (emscripten), cmake and curl. Output, gitignored:
#   wasm/ode/build/lib/ (ODE's build), build/ode-oracle.cjs (+ ode-oracle.wasm)
# Run the oracle with: node --no-experimental-fetch wasm/ode/build/ode-oracle.cjs [options] FILE
# (emscripten 3.1.6's loader tries fetch() on a file path under Node 20 otherwise).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/build}"
version=0.16.2
tarball="ode_$version.orig.tar.gz"
sha256=b26aebdcb015e2d89720ef48e0cb2e8a3ca77915f89d853893e7cc861f810f22
url="http://deb.debian.org/debian/pool/main/o/ode/$tarball"
for tool in emcc emcmake emmake cmake curl sha256sum; do
  command -v "$tool" >/dev/null 2>&1 || { echo "ode-wasm: $tool not found (apt-get install emscripten cmake curl)" >&2; exit 1; }
done
mkdir -p "$out"
if [ ! -f "$out/$tarball" ]; then
  curl -fsS -o "$out/$tarball.part" "$url" || { echo "ode-wasm: cannot fetch $url" >&2; exit 1; }
  mv "$out/$tarball.part" "$out/$tarball"
fi
echo "$sha256  $out/$tarball" | sha256sum -c --quiet - || { echo "ode-wasm: $tarball does not match its SHA-256; delete it and rerun" >&2; exit 1; }
src="$out/ode-$version"
[ -d "$src" ] || tar xzf "$out/$tarball" -C "$out"
lib="$out/lib"
if [ ! -f "$lib/libode.a" ]; then
  mkdir -p "$lib"
  # double precision, as Debian's libode; no trimesh, threads, demos or tests: boxes on a plane need none
  (cd "$lib" && emcmake cmake "$src" -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=OFF -DODE_DOUBLE_PRECISION=ON \
    -DODE_WITH_DEMOS=OFF -DODE_WITH_TESTS=OFF -DODE_WITH_OPCODE=OFF -DODE_NO_THREADING_INTF=ON \
    -DODE_NO_BUILTIN_THREADING_IMPL=ON >cmake.log)
  # ODE's generated config.h knows no WebAssembly platform (Linux's definitions serve) and takes
  # the build machine's x86 for the target's (PENTIUM selects an x86 timer)
  sed -i 's/^#error "Need some help identifying the platform!"/#define ODE_PLATFORM_LINUX/; s/^#define PENTIUM 1$//' "$lib/ode/src/config.h"
  (cd "$lib" && emmake make -j"$(nproc)" >make.log)
fi
# -ffp-contract=off as every other build of the kernel (wasm/build.sh, ../oracle/build.sh)
flags=(-O2 -std=c11 -D_DEFAULT_SOURCE -ffp-contract=off -DdIDEDOUBLE -I "$lib/include" -I "$src/include")
objs=()
for f in "$here/../oracle/ode-oracle.c" "$here/../oracle/json.c" "$here/../kernel.c"; do
  o="$lib/$(basename "$f" .c).o"
  emcc "${flags[@]}" -c "$f" -o "$o"
  objs+=("$o")
done
# linked at -O0: the objects are optimised already, and -O2's JavaScript pass needs acorn, which Debian's emscripten lacks
emcc -O0 -o "$out/ode-oracle.js" "${objs[@]}" "$lib/libode.a" -sENVIRONMENT=node -sNODERAWFS=1 -sALLOW_MEMORY_GROWTH=1 -sEXIT_RUNTIME=1 -lm
# emscripten writes CommonJS; the project's package.json makes .js a module
mv "$out/ode-oracle.js" "$out/ode-oracle.cjs"
echo "built $out/ode-oracle.cjs ($(wc -c <"$out/ode-oracle.wasm") bytes of wasm)" >&2
