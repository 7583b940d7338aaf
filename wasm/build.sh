#!/usr/bin/env bash
# Rebuilds wasm/kernel.wasm from wasm/kernel.c with emscripten.
# The output is committed; tests/kernel.test.ts checks that a rebuild matches it byte for byte (skipped without emcc).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/kernel.wasm}"
exports='_k_sin,_k_cos,_k_tanh,_k_exp,_k_atan2,_k_create,_k_destroy,_k_max_limbs,_k_max_neurons,_k_max_conns,_k_parent,_k_axis,_k_q0rel,_k_fn,_k_thr,_k_conn_start,_k_conn_count,_k_conn_src,_k_conn_w,_k_joint_neuron,_k_in,_k_out,_k_signals,_k_configure,_k_step'
# -ffp-contract=off: no fused multiply-add, so the bits do not depend on the engine.
emcc "$here/kernel.c" -O2 -ffp-contract=off --no-entry -s STANDALONE_WASM=1 \
  -s EXPORTED_FUNCTIONS="$exports" -s INITIAL_MEMORY=8388608 -s ALLOW_MEMORY_GROWTH=0 \
  -s TOTAL_STACK=65536 -s ERROR_ON_UNDEFINED_SYMBOLS=1 -s FILESYSTEM=0 \
  -o "$out"
test -s "$out"
echo "built $out ($(wc -c <"$out") bytes)"
