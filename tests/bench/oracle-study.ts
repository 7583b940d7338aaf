/**
 * Random creatures in ODE (the oracle) and in Rapier, side by side: the
 * calibration figures of docs/oracle.md.
 *
 *   ./bin/upright random --seed 11 --count 500 --world authors > /tmp/g.json
 *   node --import tsx tests/bench/oracle-study.ts --genomes /tmp/g.json [--rapier [--rapier-friction 1]] [--oracle="--contacts 1"] [--out FILE]
 *   node --import tsx tests/bench/oracle-study.ts --random 11:500 --limb-stretch 6,1,1   # the other reading of the limb's ×6
 *
 * Prints, for each engine and both fitness variants, the statistics of
 * server/stats.ts (mean, sd, median, max, share ≥ 0.5 and ≥ 10, flagged) as
 * one JSON object; --out also writes every creature's scores. At most two
 * processes (oracle) or worker threads (Rapier) at once.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { parseArgs } from 'node:util';
import { type Genome, parseGenome } from '../../shared/genome.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { AUTHORS_PRIORS, oracleParams, worldEvaluationParams } from '../../shared/worlds.ts';
import type { FitnessVariant } from '../../shared/params.ts';
import { loadNodeKernel } from '../../server/node-engine.ts';
import { oracleEvaluate } from '../../server/oracle.ts';
import { WorkerPool } from '../../server/pool.ts';
import { evaluateAllOrdered, scoreStats, statsOf } from '../../server/stats.ts';

const { values } = parseArgs({
  options: {
    genomes: { type: 'string' },
    random: { type: 'string' },
    'limb-stretch': { type: 'string' },
    generation: { type: 'string' },
    oracle: { type: 'string' },
    rapier: { type: 'boolean' },
    'rapier-friction': { type: 'string' },
    'no-ode': { type: 'boolean' },
    out: { type: 'string' },
  },
});
const kernel = await loadNodeKernel();
let genomes: Genome[];
if (values.genomes) genomes = (JSON.parse(readFileSync(values.genomes, 'utf8')) as unknown[]).map((g) => parseGenome(g));
else if (values.random) {
  // as `./bin/upright random --seed S --count N --world authors` draws them, with the limb's stretch optionally changed
  const [seed, count] = values.random.split(':').map(Number);
  const stretch = values['limb-stretch']?.split(',').map(Number) as [number, number, number] | undefined;
  const priors = stretch ? { ...AUTHORS_PRIORS, stretch: { ...AUTHORS_PRIORS.stretch!, LIMB: stretch } } : AUTHORS_PRIORS;
  genomes = Array.from({ length: count }, (_, i) => randomGenome(Rng.from(seed, i), kernel, priors).genome);
} else throw new Error('--genomes FILE or --random SEED:COUNT is required');
const generation = Number(values.generation ?? 0);
const oracleArgs = values.oracle ? values.oracle.split(/\s+/).filter(Boolean) : [];
const report: Record<string, unknown> = { creatures: genomes.length, generation, oracleArgs, limbStretch: values['limb-stretch'] ?? '1,1,6' };
const perCreature: Record<string, unknown> = {};
const t0 = Date.now();

if (!values['no-ode']) {
  let done = 0;
  // the authors' world as they ran it (1 ms, mu 1), whatever Rapier's calibrated world uses
  const ode = await oracleEvaluate(genomes, oracleParams(worldEvaluationParams('authors', { generation })), {
    kernel,
    args: oracleArgs,
    onResult: () => {
      if (++done % 50 === 0) process.stderr.write(`ode: ${done}/${genomes.length} (${((Date.now() - t0) / 1000).toFixed(0)} s)\n`);
    },
  });
  const flagged = ode.filter((r) => r.flags.length > 0).length;
  report.ode = {
    paper: scoreStats(ode.map((r) => r.paper.fitness), flagged),
    authorsCode: scoreStats(ode.map((r) => r.authorsCode.fitness), flagged),
    flags: countFlags(ode),
    odeMessages: ode.reduce((n, r) => n + (r.odeMessages > 0 ? 1 : 0), 0),
    seconds: (Date.now() - t0) / 1000,
  };
  perCreature.ode = ode.map((r) => ({ paper: r.paper, authorsCode: r.authorsCode, flags: r.flags, z0: r.z0, head: r.head, odeMessages: r.odeMessages }));
}

if (values.rapier) {
  const t1 = Date.now();
  const pool = await WorkerPool.create({ workers: 2 });
  // --rapier-friction 1: the authors' world as it was before its friction was calibrated (45c4a21)
  const sim = values['rapier-friction'] === undefined ? {} : { friction: Number(values['rapier-friction']) };
  try {
    const rapier: Record<string, unknown> = { friction: worldEvaluationParams('authors', { sim }).sim.friction };
    for (const variant of ['paper', 'authors-code'] as FitnessVariant[]) {
      const results = await evaluateAllOrdered(pool, genomes, worldEvaluationParams('authors', { generation, sim, fitness: { variant } }));
      rapier[variant === 'paper' ? 'paper' : 'authorsCode'] = statsOf(results);
      rapier[variant === 'paper' ? 'flags' : 'flagsAuthorsCode'] = countFlags(results);
      perCreature[`rapier-${variant}`] = results.map((r) => ({ fitness: r.fitness, area: r.area, damage: r.damage, flags: r.flags }));
    }
    rapier.seconds = (Date.now() - t1) / 1000;
    report.rapier = rapier;
  } finally {
    await pool.close();
  }
}

function countFlags(rs: readonly { flags: readonly string[] }[]): Record<string, number> {
  const c: Record<string, number> = {};
  for (const r of rs) for (const f of r.flags) c[f] = (c[f] ?? 0) + 1;
  return c;
}

process.stdout.write(JSON.stringify(report, null, 1) + '\n');
if (values.out) writeFileSync(values.out, JSON.stringify({ report, perCreature }) + '\n');
