/**
 * Calibrating a Rapier world against the ODE oracle on the same random
 * creatures (docs/RESULTS.md, "The authors' world"). ODE's results are cached
 * (they cost ~4 s a creature); each Rapier variant is a list of --set
 * settings, evaluated in turn over the same genomes.
 *
 *   node --import tsx tests/bench/calibrate.ts --count 100 [--seed 1] [--cache data/ode-cache.json] \
 *     --variant 'base=' --variant 'soft=sim.contactNaturalFrequency=5' --variant 'g50=sim.motorGain=50;sim.solverIterations=8'
 *
 * Prints, per engine/variant: the population figures of `stats`, and against
 * ODE the median and quartiles of log10(f_rapier + 0.01) − log10(f_ode + 0.01)
 * (a creature-by-creature bias, robust to the chaos that makes single creatures
 * differ) and the Spearman rank correlation.
 */
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';
import { parseArgs } from 'node:util';
import { applySettings, evaluationParamsFor, presetParams } from '../../shared/evolution.ts';
import { loadNodeKernel } from '../../server/node-engine.ts';
import { WorkerPool } from '../../server/pool.ts';
import { evaluateAllOrdered, randomCreatures, statsOf } from '../../server/stats.ts';
import { oracleEvaluate } from '../../server/oracle.ts';
import { oracleParams } from '../../shared/worlds.ts';

const { values } = parseArgs({
  options: {
    count: { type: 'string' },
    seed: { type: 'string' },
    cache: { type: 'string' },
    variant: { type: 'string', multiple: true },
    'ode-args': { type: 'string' },
    variantFitness: { type: 'string' },
  },
});
const count = Number(values.count ?? 100);
const seed = Number(values.seed ?? 1);
const odeArgs = (values['ode-args'] ?? '').split(' ').filter(Boolean);
const cachePath = values.cache ?? `data/ode-cache-s${seed}${odeArgs.length ? '-' + odeArgs.join('_') : ''}.json`;
const base = presetParams('paper-b', {}, 'authors');
const kernel = await loadNodeKernel();
const genomes = randomCreatures(base, seed, count, kernel);

type Row = { fitness: number; flags: readonly string[]; area: number; damage: number; distance?: number };
let ode: Row[] = existsSync(cachePath) ? (JSON.parse(readFileSync(cachePath, 'utf8')) as Row[]) : [];
if (ode.length < count) {
  const t0 = Date.now();
  const odeParams = oracleParams(evaluationParamsFor(base, 0));
  const more = await oracleEvaluate(genomes.slice(ode.length), odeParams, { kernel, args: odeArgs });
  ode = ode.concat(more.map((r) => ({ fitness: r.fitness, flags: r.flags, area: r.paper.area, damage: r.paper.damage })));
  mkdirSync(dirname(cachePath), { recursive: true });
  writeFileSync(cachePath, JSON.stringify(ode));
  process.stderr.write(`ode: ${more.length} creatures in ${((Date.now() - t0) / 1000).toFixed(0)} s, cached in ${cachePath}\n`);
}
ode = ode.slice(0, count);

const log = (x: number) => Math.log10(Math.max(0, x) + 0.01);
function ranks(xs: readonly number[]): number[] {
  const order = xs.map((x, i) => ({ x, i })).sort((a, b) => a.x - b.x);
  const r = new Array<number>(xs.length);
  order.forEach((o, k) => (r[o.i] = k));
  return r;
}
function spearman(a: readonly number[], b: readonly number[]): number {
  const ra = ranks(a), rb = ranks(b);
  const n = a.length, m = (n - 1) / 2;
  let num = 0, da = 0, db = 0;
  for (let i = 0; i < n; i++) {
    num += (ra[i] - m) * (rb[i] - m);
    da += (ra[i] - m) ** 2;
    db += (rb[i] - m) ** 2;
  }
  return num / Math.sqrt(da * db);
}
const q = (xs: number[], p: number) => [...xs].sort((a, b) => a - b)[Math.floor(p * (xs.length - 1))];
const fmt = (s: ReturnType<typeof statsOf>) =>
  `mean ${s.mean.toFixed(3)} sd ${s.sd.toFixed(3)} median ${s.median.toFixed(3)} max ${s.max.toFixed(2)} ≥0.5 ${(100 * s.shareAtLeast['0.5']).toFixed(1)}% ≥10 ${(100 * s.shareAtLeast['10']).toFixed(1)}% flagged ${s.flagged}`;

console.log(`${count} random authors'-world creatures, seed ${seed}, paper-b generation 0, printed fitness`);
console.log(`ode${odeArgs.length ? ' ' + odeArgs.join(' ') : ''}: ${fmt(statsOf(ode))}`);
const pool = await WorkerPool.create({ workers: 2 });
for (const v of values.variant ?? ['base=']) {
  const eq = v.indexOf('=');
  const name = v.slice(0, eq);
  const settings = v.slice(eq + 1).split(';').filter(Boolean);
  const params = applySettings(base, settings);
  const t0 = Date.now();
  const results = await evaluateAllOrdered(pool, genomes, evaluationParamsFor(params, 0));
  const d = results.map((r, i) => log(r.fitness) - log(ode[i].fitness));
  console.log(
    `${name} [${settings.join(' ')}]: ${fmt(statsOf(results))}; vs ode: log10 ratio median ${q(d, 0.5).toFixed(2)} (quartiles ${q(d, 0.25).toFixed(2)}, ${q(d, 0.75).toFixed(2)}), spearman ${spearman(
      results.map((r) => r.fitness),
      ode.map((r) => r.fitness),
    ).toFixed(2)}; ${((Date.now() - t0) / 1000).toFixed(0)} s`,
  );
}
await pool.close();
