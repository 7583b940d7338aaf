/**
 * ODE in WebAssembly against native ODE: the same oracle (wasm/oracle) built
 * both ways, on the same random creatures of the authors' world. Does the
 * WebAssembly build give the same bits, or at least the same population, and
 * what does it cost? (docs/oracle.md, "ODE in WebAssembly".)
 *
 *   bash wasm/ode/build.sh        # once: fetches ODE's source, builds wasm/ode/build/ode-oracle.cjs
 *   node --import tsx tests/bench/ode-wasm.ts [--count 100] [--seed 1] [--generation 0]
 *
 * One process at a time, native and WebAssembly alternately (which goes first
 * alternates too), each creature's wall time from spawn to exit, Node's
 * start-up included for WebAssembly (`--startup` measures that alone).
 */
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { loadNodeKernel } from '../../server/node-engine.ts';
import { ensureOracleBuilt, runOracle } from '../../server/oracle.ts';
import { phenotypeOf } from '../../server/phenotype.ts';
import { scoreStats } from '../../server/stats.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { AUTHORS_PRIORS, oracleParams, worldEvaluationParams } from '../../shared/worlds.ts';

const { values } = parseArgs({ options: { count: { type: 'string' }, seed: { type: 'string' }, generation: { type: 'string' } } });
const count = Number(values.count ?? 100);
const seed = Number(values.seed ?? 1);
const generation = Number(values.generation ?? 0);
const wasm = join(import.meta.dirname, '../../wasm/ode/build/ode-oracle.cjs');
if (!existsSync(wasm)) {
  console.error(`no ${wasm}: build it first with bash wasm/ode/build.sh`);
  process.exit(1);
}
const kernel = await loadNodeKernel();
const native = ensureOracleBuilt();
const params = oracleParams(worldEvaluationParams('authors', { generation }));
// as `./bin/upright random --seed S --count N --world authors` draws them
const phenotypes = Array.from({ length: count }, (_, i) => phenotypeOf(randomGenome(Rng.from(seed, i), kernel, AUTHORS_PRIORS).genome, params, kernel));
// emscripten 3.1.6's loader would fetch() the .wasm by path under Node 20 without this
const viaWasm = ['--no-experimental-fetch', wasm];

const timed = async <T>(f: () => Promise<T>): Promise<[T, number]> => {
  const t = performance.now();
  const r = await f();
  return [r, (performance.now() - t) / 1000];
};
const rows: { nativeFit: number; wasmFit: number; same: boolean; nativeS: number; wasmS: number; simSeconds: number }[] = [];
for (const [i, p] of phenotypes.entries()) {
  const runNative = () => timed(() => runOracle(p, [], native));
  const runWasm = () => timed(() => runOracle(p, viaWasm, process.execPath));
  const [[n, nS], [w, wS]] = i % 2 ? [await runNative(), await runWasm()] : (([b, a]) => [a, b])([await runWasm(), await runNative()]);
  rows.push({ nativeFit: n.paper.fitness, wasmFit: w.paper.fitness, same: JSON.stringify(n) === JSON.stringify(w), nativeS: nS, wasmS: wS, simSeconds: n.simSeconds });
}
const [, startup] = await timed(() => runOracle('{}', viaWasm, process.execPath).catch(() => null));
const stats = (xs: number[]) => scoreStats(xs, 0);
const med = (xs: number[]) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const ratios = rows.map((r) => r.wasmS / r.nativeS);
const f = (s: ReturnType<typeof stats>) =>
  `mean ${s.mean.toFixed(3)}, sd ${s.sd.toFixed(2)}, median ${s.median.toFixed(3)}, max ${s.max.toFixed(1)}, ≥ 0.5 ${(100 * s.shareAtLeast['0.5']).toFixed(1)}%, ≥ 10 ${(100 * s.shareAtLeast['10']).toFixed(1)}%`;
console.log(`${count} random creatures of seed ${seed}, generation ${generation}, the authors' world in ODE (printed fitness)`);
console.log(`native:      ${f(stats(rows.map((r) => r.nativeFit)))}`);
console.log(`WebAssembly: ${f(stats(rows.map((r) => r.wasmFit)))}`);
console.log(`the same output, bit for bit: ${rows.filter((r) => r.same).length} of ${count}`);
console.log(
  `wall time per creature, WebAssembly over native: min ${Math.min(...ratios).toFixed(2)}, median ${med(ratios).toFixed(2)}; totals ${rows.reduce((a, r) => a + r.nativeS, 0).toFixed(1)} s native, ${rows.reduce((a, r) => a + r.wasmS, 0).toFixed(1)} s WebAssembly, for ${rows.reduce((a, r) => a + r.simSeconds, 0).toFixed(0)} simulated s; Node's start-up alone ${startup.toFixed(2)} s`,
);
