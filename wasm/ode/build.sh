#!/usr/bin/env bash
# Builds ODE 0.16.2, the authors' engine, for WebAssembly with emscripten:
# the engine module of shared/ode.ts (engine.c over world.c), which evolves,
# archives and replays runs of sim.engine 'ode' in Node and the browser, and
# the oracle (../oracle/ode-oracle.c, json.c, world.c and ../kernel.c) linked
# against it as a Node program (docs/oracle.md, "ODE as the engine"). ODE's source is Debian's tarball of
# the same release as libode-dev, fetched from the Debian archive and checked
# against its SHA-256; nothing of it is kept in the repository.
# Needs emcc, emcmake (emscripten), cmake and curl. Output, gitignored:
#   wasm/ode/build/lib-simd/ (ODE's build), build/ode-engine.wasm, build/ode-oracle.cjs (+ ode-oracle.wasm)
# ODE_ORACLE_WASM=0 builds the engine only.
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
# WebAssembly's 128-bit SIMD (every browser since 2021, Node 16 on): ODE's step 12% faster, and the same bits
# (the vectorised operations are the same IEEE operations in the same order: tests/bench/ode-engine.ts --vs)
simd=-msimd128
# ODE's assertion messages hold __FILE__: mapped to a fixed name, the module's bytes do not depend on
# where the checkout is (ode-engine.sha256 pins them)
prefix="-ffile-prefix-map=$src=ode-$version"
lib="$out/lib-simd"
# the build's flags, without the checkout's path: a library built with others is built again
stamp="simd128 file-prefix-map"
if [ ! -f "$lib/libode.a" ] || [ "$(cat "$lib/flags" 2>/dev/null)" != "$stamp" ]; then
  rm -rf "$lib"
  mkdir -p "$lib"
  # double precision, as Debian's libode; no trimesh, threads, demos or tests: boxes on a plane need none
  (cd "$lib" && CFLAGS="$simd $prefix" CXXFLAGS="$simd $prefix" emcmake cmake "$src" -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=OFF -DODE_DOUBLE_PRECISION=ON \
    -DODE_WITH_DEMOS=OFF -DODE_WITH_TESTS=OFF -DODE_WITH_OPCODE=OFF -DODE_NO_THREADING_INTF=ON \
    -DODE_NO_BUILTIN_THREADING_IMPL=ON >cmake.log)
  # ODE's generated config.h knows no WebAssembly platform (Linux's definitions serve) and takes
  # the build machine's x86 for the target's (PENTIUM selects an x86 timer)
  sed -i 's/^#error "Need some help identifying the platform!"/#define ODE_PLATFORM_LINUX/; s/^#define PENTIUM 1$//' "$lib/ode/src/config.h"
  (cd "$lib" && emmake make -j"$(nproc)" >make.log)
  echo "$stamp" >"$lib/flags"
fi
# -ffp-contract=off as every other build of the kernel (wasm/build.sh, ../oracle/build.sh)
flags=(-O2 "$simd" "$prefix" -std=c11 -D_DEFAULT_SOURCE -ffp-contract=off -DdIDEDOUBLE -I "$lib/include" -I "$src/include")
compile() { # FILE: its object in $lib, rebuilt when the source is newer
  local o="$lib/$(basename "$1" .c).o"
  [ "$o" -nt "$1" ] && [ "$o" -nt "$here/world.h" ] || emcc "${flags[@]}" -c "$1" -o "$o"
  echo "$o"
}
# the engine (shared/ode.ts): a standalone module, no JavaScript glue, the same bytes for Node and the browser;
# its only imports are env.ode_fatal (ODE's error handler; the host throws) and four WASI calls nothing makes
exports=_owx_params,_owx_boxes,_owx_max_boxes,_owx_error,_owx_create,_owx_state,_owx_vel,_owx_touching,_owx_advance,_owx_messages,_owx_contact_points,_owx_stretch,_owx_destroy
em++ -O2 "$simd" "$(compile "$here/engine.c")" "$(compile "$here/world.c")" "$lib/libode.a" --no-entry -sSTANDALONE_WASM=1 \
  -sEXPORTED_FUNCTIONS="$exports" -sALLOW_MEMORY_GROWTH=1 -sFILESYSTEM=0 -sERROR_ON_UNDEFINED_SYMBOLS=0 \
  -o "$out/ode-engine.part.wasm" 2> >(grep -v "undefined symbol: ode_fatal" >&2)
mv "$out/ode-engine.part.wasm" "$out/ode-engine.wasm"
echo "built $out/ode-engine.wasm ($(wc -c <"$out/ode-engine.wasm") bytes)" >&2
# runs archived in ODE replay to the bit only in the same module: ode-engine.sha256 pins the project's
# (emscripten 3.1.6 of Debian bookworm); tests/ode-engine.test.ts fails on another
(cd "$out" && sha256sum -c --quiet "$here/ode-engine.sha256" >/dev/null 2>&1) ||
  echo "ode-wasm: WARNING: ode-engine.wasm is not the pinned build ($here/ode-engine.sha256; emcc $(emcc --version | head -1 | grep -o '[0-9][0-9.]*' | head -1)): runs evolved elsewhere in ODE may not replay their scores here" >&2
[ "${ODE_ORACLE_WASM:-1}" = 0 ] && exit 0
# the oracle as a Node program (tests/bench/ode-wasm.ts): linked at -O0, the objects being optimised already,
# since -O2's JavaScript pass needs acorn, which Debian's emscripten lacks
objs=()
for f in "$here/../oracle/ode-oracle.c" "$here/../oracle/json.c" "$here/world.c" "$here/../kernel.c"; do objs+=("$(compile "$f")"); done
emcc -O0 -o "$out/ode-oracle.js" "${objs[@]}" "$lib/libode.a" -sENVIRONMENT=node -sNODERAWFS=1 -sALLOW_MEMORY_GROWTH=1 -sEXIT_RUNTIME=1 -lm
# emscripten writes CommonJS; the project's package.json makes .js a module
mv "$out/ode-oracle.js" "$out/ode-oracle.cjs"
echo "built $out/ode-oracle.cjs ($(wc -c <"$out/ode-oracle.wasm") bytes of wasm)" >&2
