/**
 * What ODE costs as the evolution engine: the same random creatures of the
 * authors' world at 1 ms, scored by the whole evaluator (evaluate(), in
 * this process) in Rapier and in ODE's WebAssembly engine, and optionally in
 * a second build of the ODE module (--vs PATH, e.g. one built with other
 * compiler flags), interleaved creature by creature and repeated, so that a
 * noisy machine loads every variant alike. Prints µs of wall time per
 * creature-step, min and median over the repeats, the creatures ODE took
 * longest over per step (with their box counts), and whether the second
 * build gives the same bits.
 *
 *   npm run build:ode
 *   node --import tsx tests/bench/ode-engine.ts [--count 20] [--seed 1] [--repeats 3] [--seconds 2] [--vs PATH]
 */
import { readFileSync } from 'node:fs';
import { parseArgs } from 'node:util';
import { loadNodeEngine, readKernelBytes, readOdeBytes } from '../../server/node-engine.ts';
import { type Engine, loadEngine } from '../../shared/engine.ts';
import type { Genome } from '../../shared/genome.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { evaluate } from '../../shared/simulate.ts';
import { AUTHORS_PRIORS, worldEvaluationParams } from '../../shared/worlds.ts';
import { toExactJson } from '../helpers/canonical.ts';

const { values } = parseArgs({
  options: { count: { type: 'string' }, seed: { type: 'string' }, repeats: { type: 'string' }, seconds: { type: 'string' }, vs: { type: 'string' } },
});
const count = Number(values.count ?? 20);
const seed = Number(values.seed ?? 1);
const repeats = Number(values.repeats ?? 3);
const seconds = Number(values.seconds ?? 2);

const rapierParams = worldEvaluationParams('authors', { fitness: { baseSeconds: seconds } });
const odeParams = worldEvaluationParams('authors', { sim: { engine: 'ode' }, fitness: { baseSeconds: seconds } });
const variants: { name: string; engine: Engine; params: typeof rapierParams }[] = [
  { name: "Rapier's authors' world", engine: await loadNodeEngine(rapierParams.sim.rapierBuild), params: rapierParams },
  { name: 'ODE (wasm/ode/build/ode-engine.wasm)', engine: await loadEngine(odeParams.sim.rapierBuild, readKernelBytes(), readOdeBytes()), params: odeParams },
];
if (values.vs) variants.push({ name: `ODE (${values.vs})`, engine: await loadEngine(odeParams.sim.rapierBuild, readKernelBytes(), readFileSync(values.vs)), params: odeParams });

const kernel = variants[0].engine.kernel;
const genomes: Genome[] = Array.from({ length: count }, (_, i) => randomGenome(Rng.from(seed, i), kernel, AUTHORS_PRIORS).genome);
for (const v of variants) evaluate(v.engine, genomes[0], v.params); // warms the JIT

const seconds_ = variants.map(() => [] as number[]);
const steps = variants.map(() => 0);
const results = variants.map(() => [] as string[]);
/** ODE's µs per step of each creature, in the first repeat, and its boxes. */
const perCreature: { us: number; limbs: number }[] = [];
for (let r = 0; r < repeats; r++) {
  const total = variants.map(() => 0);
  for (const [i, g] of genomes.entries()) {
    // the order of the variants turns with each creature
    for (let k = 0; k < variants.length; k++) {
      const j = (i + r + k) % variants.length;
      const v = variants[j];
      const t = performance.now();
      const res = evaluate(v.engine, g, v.params);
      total[j] += performance.now() - t;
      if (r === 0) {
        steps[j] += res.steps;
        results[j].push(toExactJson(res));
        if (j === 1) perCreature.push({ us: (1000 * (performance.now() - t)) / Math.max(1, res.steps), limbs: res.limbs });
      }
    }
  }
  total.forEach((ms, j) => seconds_[j].push(ms));
}
const median = (xs: number[]) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};
console.log(`${count} random creatures of seed ${seed}, ${seconds} s each at 1 ms, ${repeats} repeats, interleaved`);
for (const [j, v] of variants.entries()) {
  const us = seconds_[j].map((ms) => (1000 * ms) / steps[j]);
  console.log(`${v.name}: µs per creature-step min ${Math.min(...us).toFixed(1)}, median ${median(us).toFixed(1)} (${steps[j]} steps)`);
}
const slowest = [...perCreature].sort((a, b) => b.us - a.us).slice(0, 3);
console.log(`ODE's slowest creatures per step: ${slowest.map((c) => `${c.us.toFixed(0)} µs (${c.limbs} boxes)`).join(', ')}`);
if (values.vs) {
  const same = results[1].filter((x, i) => x === results[2][i]).length;
  console.log(`the second ODE build gives the same bits as the first for ${same} of ${count} creatures`);
}
