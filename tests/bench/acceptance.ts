/**
 * The f_min that keeps an acceptance rate: `node --import tsx tests/bench/acceptance.ts
 * --preset P [--world W] [--seed S] [--count N] [--share X]... [--set PATH=VALUE]... [--vs PATH=VALUE]... [--workers W]`.
 *
 * Scores a run's first N generation-0 tries (as `upright stats` does) under preset P with the
 * `--set` settings, and prints for each share X the score that X of them reach (the f_min that
 * would screen for that share) beside the share the preset's own f_min accepts. With `--vs`,
 * the same creatures are scored a second time with those settings added: how a rule change
 * moves the distribution (issue 13, item 7: a new rule keeps the paper's acceptance rate).
 */
import { parseArgs } from 'node:util';
import { loadNodeKernel } from '../../server/node-engine.ts';
import { type Evaluator, InlineEvaluator } from '../../server/evaluator.ts';
import { WorkerPool } from '../../server/pool.ts';
import { randomStats } from '../../server/stats.ts';
import { runParamsOption } from '../../server/commands/common.ts';
import { applySettings } from '../../shared/evolution.ts';

const { values } = parseArgs({
  options: {
    preset: { type: 'string' },
    world: { type: 'string' },
    seed: { type: 'string' },
    count: { type: 'string' },
    share: { type: 'string', multiple: true },
    set: { type: 'string', multiple: true },
    vs: { type: 'string', multiple: true },
    workers: { type: 'string' },
  },
});
const seed = Number(values.seed ?? 3);
const count = Number(values.count ?? 500);
const shares = (values.share ?? ['0.2', '0.26']).map(Number);
const kernel = await loadNodeKernel();
// the CLI's reading of --preset, --world and --set, with its messages
const { preset, params: base } = runParamsOption(values);

/** The score reached by a share x of the scores: the x-upper quantile (nearest rank). */
function upperQuantile(sorted: readonly number[], x: number): number {
  const k = Math.min(sorted.length - 1, Math.max(0, Math.ceil(x * sorted.length) - 1));
  return sorted[k];
}

const variants: [string, typeof base][] = [['as set', base]];
if (values.vs?.length) variants.push([`+ ${values.vs.join(' ')}`, applySettings(base, values.vs)]);
const out: Record<string, unknown> = {};
for (const [label, params] of variants) {
  const evaluator: Evaluator = values.workers ? await WorkerPool.create({ workers: Number(values.workers) }) : new InlineEvaluator();
  const { stats, results } = await randomStats(evaluator, params, { seed, count, generation: 0, kernel });
  const sorted = results.map((r) => r.fitness).sort((a, b) => b - a);
  await evaluator.close();
  const fmin = params.minScore;
  out[label] = {
    ...stats,
    minScore: fmin,
    acceptedByMinScore: fmin === null ? null : sorted.filter((s) => s >= fmin).length / sorted.length,
    minScoreForShare: Object.fromEntries(shares.map((x) => [String(x), upperQuantile(sorted, x)])),
  };
}
console.log(JSON.stringify({ preset, world: base.world ?? 'metric', seed, count, set: values.set ?? [], variants: out }, null, 2));
