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
 * start-up included for WebAssembly (measured alone at the end); and, between
 * them, the same creature scored in Rapier's authors' world at 1 ms in this
 * process, for the cost of the two engines side by side.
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
import { loadNodeEngine } from '../../server/node-engine.ts';
import { evaluate } from '../../shared/simulate.ts';
import type { Genome } from '../../shared/genome.ts';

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
const genomes: Genome[] = Array.from({ length: count }, (_, i) => randomGenome(Rng.from(seed, i), kernel, AUTHORS_PRIORS).genome);
const phenotypes = genomes.map((g) => phenotypeOf(g, params, kernel));
const rapierParams = worldEvaluationParams('authors', { generation });
const rapier = await loadNodeEngine(rapierParams.sim.rapierBuild);
evaluate(rapier, genomes[0], rapierParams); // warms the JIT
// emscripten 3.1.6's loader would fetch() the .wasm by path under Node 20 without this
const viaWasm = ['--no-experimental-fetch', wasm];
const AUTHORS_DT_S = params.sim.dt;

const timed = async <T>(f: () => Promise<T>): Promise<[T, number]> => {
  const t = performance.now();
  const r = await f();
  return [r, (performance.now() - t) / 1000];
};
const rows: { nativeFit: number; wasmFit: number; same: boolean; nativeS: number; wasmS: number; rapierS: number; simSeconds: number }[] = [];
for (const [i, p] of phenotypes.entries()) {
  const runNative = () => timed(() => runOracle(p, [], native));
  const runWasm = () => timed(() => runOracle(p, viaWasm, process.execPath));
  const first = i % 2 ? await runNative() : await runWasm();
  const [, rapierS] = await timed(async () => evaluate(rapier, genomes[i], rapierParams));
  const second = i % 2 ? await runWasm() : await runNative();
  const [[n, nS], [w, wS]] = i % 2 ? [first, second] : [second, first];
  rows.push({ nativeFit: n.paper.fitness, wasmFit: w.paper.fitness, same: JSON.stringify(n) === JSON.stringify(w), nativeS: nS, wasmS: wS, rapierS, simSeconds: n.simSeconds });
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
const perStep = (k: 'nativeS' | 'wasmS' | 'rapierS') => ((1e6 * rows.reduce((a, r) => a + r[k], 0)) / rows.reduce((a, r) => a + r.simSeconds / AUTHORS_DT_S, 0)).toFixed(0);
console.log(`µs of wall time per creature-step (1 ms): native ODE ${perStep('nativeS')}, WebAssembly ODE ${perStep('wasmS')}, Rapier's authors' world (the whole evaluator, in process) ${perStep('rapierS')}`);
console.log(
  `wall time per creature, WebAssembly over native: min ${Math.min(...ratios).toFixed(2)}, median ${med(ratios).toFixed(2)}; totals ${rows.reduce((a, r) => a + r.nativeS, 0).toFixed(1)} s native, ${rows.reduce((a, r) => a + r.wasmS, 0).toFixed(1)} s WebAssembly, for ${rows.reduce((a, r) => a + r.simSeconds, 0).toFixed(0)} simulated s; Node's start-up alone ${startup.toFixed(2)} s`,
);
