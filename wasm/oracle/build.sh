#!/usr/bin/env bash
# Builds the ODE oracle (docs/oracle.md): ode-oracle.c and json.c with the
# project's controller kernel, ../kernel.c, compiled natively. Needs a C
# compiler and Debian's libode-dev (ODE 0.16, double precision).
# Output: wasm/oracle/build/ode-oracle and build/motor-probe (gitignored).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/build}"
cc="${CC:-cc}"
command -v "$cc" >/dev/null 2>&1 || { echo "oracle: no C compiler ($cc); apt-get install gcc" >&2; exit 1; }
pkg-config --exists ode 2>/dev/null || { echo "oracle: ODE not found by pkg-config; apt-get install libode-dev pkg-config" >&2; exit 1; }
mkdir -p "$out"
# -ffp-contract=off: no fused multiply-add, as the wasm kernel is built (wasm/build.sh)
flags=(-O2 -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra -ffp-contract=off)
"$cc" "${flags[@]}" -o "$out/ode-oracle" "$here/ode-oracle.c" "$here/json.c" "$here/../ode/world.c" "$here/../kernel.c" $(pkg-config --cflags --libs ode) -lm
"$cc" "${flags[@]}" -o "$out/motor-probe" "$here/motor-probe.c" $(pkg-config --cflags --libs ode) -lm
echo "built $out/ode-oracle and $out/motor-probe" >&2
