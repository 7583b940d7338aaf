/**
 * Two installs of Rapier side by side, in one process: do they give the same
 * bits, and which steps faster?
 *
 *   node --import tsx tests/bench/rapier-versions.ts --a DIR --b DIR [--count 100] [--world metric|authors]
 *        [--builds simd-compat,compat,deterministic-compat] [--seed 2026] [--seconds S] [--passes 3]
 *
 * DIR is a node_modules directory holding the three @dimforge/rapier3d-*-compat
 * packages (e.g. made with `npm install --prefix /tmp/r020 --save-exact
 * @dimforge/rapier3d-simd-compat@0.20.0 ...`; "." is the project's own). Each
 * random genome of the world's priors (seed, i) is evaluated with A and with B,
 * in alternating order, and the two results are compared as bit-exact JSON in
 * every field. Rapier's own world.step() and the whole step are timed per
 * version; each pass over the set gives one figure per version, and the
 * output gives the min and median over passes (interleaving keeps a drifting
 * machine from favouring one side).
 */
import { parseArgs } from 'node:util';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { loadNodeKernel } from '../../server/node-engine.ts';
import type { Engine, Rapier } from '../../shared/engine.ts';
import { RAPIER_BUILDS, type RapierBuild } from '../../shared/params.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { Simulation } from '../../shared/simulate.ts';
import { parseWorldName, worldEvaluationParams, worldPriors } from '../../shared/worlds.ts';
import { toExactJson } from '../helpers/canonical.ts';
import { timeWorldStep } from './world-step-timer.ts';

const { values } = parseArgs({
  options: {
    a: { type: 'string' },
    b: { type: 'string' },
    count: { type: 'string' },
    world: { type: 'string' },
    builds: { type: 'string' },
    seed: { type: 'string' },
    seconds: { type: 'string' },
    passes: { type: 'string' },
    json: { type: 'boolean' },
  },
});
if (!values.a || !values.b) throw new Error('--a DIR and --b DIR (node_modules directories) are required');
const count = Number(values.count ?? 100);
const seed = Number(values.seed ?? 2026);
const passes = Number(values.passes ?? 1);
const worldName = parseWorldName(values.world);
const builds = (values.builds?.split(',') ?? [...RAPIER_BUILDS]) as RapierBuild[];

async function rapierFrom(dir: string, build: RapierBuild): Promise<{ R: Rapier; version: string }> {
  const pkg = join(resolve(dir), '@dimforge', `rapier3d-${build}`);
  const mod = (await import(pathToFileURL(join(pkg, 'dist', 'rapier.mjs')).href)) as { default?: Rapier } & Rapier;
  const R = (mod.default ?? mod) as Rapier;
  await R.init();
  return { R, version: R.version() };
}

const median = (xs: number[]) => {
  const s = [...xs].sort((x, y) => x - y);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

const report = [];
for (const build of builds) {
  const [a, b] = [await rapierFrom(values.a, build), await rapierFrom(values.b, build)];
  const engines: Engine[] = [
    { build, rapier: a.R, kernel: await loadNodeKernel() },
    { build, rapier: b.R, kernel: await loadNodeKernel() },
  ];
  const params = worldEvaluationParams(worldName, {
    sim: { rapierBuild: build },
    fitness: values.seconds ? { baseSeconds: Number(values.seconds) } : {},
  });
  const genomes = Array.from({ length: count }, (_, i) => randomGenome(Rng.from(seed, i), engines[0].kernel, worldPriors(worldName)).genome);
  const bare: number[][] = [[], []];
  const full: number[][] = [[], []];
  const differing: number[] = [];
  for (let pass = 0; pass < passes; pass++) {
    const bareMs = [0, 0], fullMs = [0, 0], steps = [0, 0];
    for (const [i, g] of genomes.entries()) {
      const json: string[] = [];
      for (const v of i % 2 ? [1, 0] : [0, 1]) {
        const sim = new Simulation(engines[v], g, params);
        const timer = timeWorldStep(sim);
        const t0 = performance.now();
        while (sim.step());
        fullMs[v] += performance.now() - t0;
        bareMs[v] += timer.ms();
        steps[v] += sim.stepIndex;
        json[v] = toExactJson(sim.result());
        sim.dispose();
      }
      if (pass === 0 && json[0] !== json[1]) differing.push(i);
    }
    for (const v of [0, 1]) {
      bare[v].push((bareMs[v] * 1000) / steps[v]);
      full[v].push((fullMs[v] * 1000) / steps[v]);
    }
  }
  const fig = (xs: number[]) => ({ min: Math.min(...xs), median: median(xs) });
  report.push({
    build,
    world: worldName,
    a: a.version,
    b: b.version,
    creatures: count,
    identical: count - differing.length,
    differing,
    bareStepMicros: { a: fig(bare[0]), b: fig(bare[1]) },
    fullStepMicros: { a: fig(full[0]), b: fig(full[1]) },
    bareRatioAoverB: fig(bare[0].map((x, k) => x / bare[1][k])),
  });
}
if (values.json) console.log(JSON.stringify(report));
else
  for (const r of report)
    console.log(
      `${r.build.padEnd(21)} ${r.world}  A ${r.a} vs B ${r.b}: ${r.identical}/${r.creatures} identical` +
        (r.differing.length ? ` (differ: ${r.differing.join(',')})` : '') +
        `  bare µs/step A ${r.bareStepMicros.a.min.toFixed(1)}/${r.bareStepMicros.a.median.toFixed(1)} B ${r.bareStepMicros.b.min.toFixed(1)}/${r.bareStepMicros.b.median.toFixed(1)}` +
        `  full A ${r.fullStepMicros.a.min.toFixed(1)}/${r.fullStepMicros.a.median.toFixed(1)} B ${r.fullStepMicros.b.min.toFixed(1)}/${r.fullStepMicros.b.median.toFixed(1)} (min/median)` +
        `  bare A/B ${r.bareRatioAoverB.min.toFixed(3)}/${r.bareRatioAoverB.median.toFixed(3)}`,
    );
