/**
 * Random-creature statistics: the calibration check of a world (MODEL.md §9).
 * N random creatures, drawn exactly as a run's generation-0 screening draws its
 * tries (randomCandidate(seed, i)), scored by a preset's fitness at generation G,
 * through any evaluator. The paper's figures for the same thing are mean 0.4,
 * sd 0.95, 0.17% ≥ 10 ([a]'s screening) and 19.6% ≥ 0.5 ([b]'s).
 */
import type { KernelMath } from '../shared/kernel.ts';
import type { EvaluationParams } from '../shared/params.ts';
import type { EvaluationResult } from '../shared/simulate.ts';
import type { Genome } from '../shared/genome.ts';
import { type EvolutionParams, evaluationParamsFor, priorsFor, randomCandidate } from '../shared/evolution.ts';
import type { Evaluator } from './evaluator.ts';

/** The thresholds the paper reports shares for: f_min of [b] and of [a]. */
export const STATS_THRESHOLDS = [0.5, 10] as const;

export interface ScoreStats {
  count: number;
  mean: number;
  /** Population standard deviation. */
  sd: number;
  median: number;
  max: number;
  /** Share of creatures scoring at least each threshold, keyed by the threshold as printed. */
  shareAtLeast: Record<string, number>;
  /** Creatures flagged, by a guard or an end rule (they score 0 and count in the mean as 0). */
  flagged: number;
  /** The flagged creatures by flag ('fell' is an end rule, the rest are guards against blow-ups); one creature counts once per kind. */
  flaggedBy: Record<string, number>;
}

export function scoreStats(scores: readonly number[], flagged: number, thresholds: readonly number[] = STATS_THRESHOLDS, flaggedBy: Record<string, number> = {}): ScoreStats {
  const n = scores.length;
  const mean = n ? scores.reduce((a, b) => a + b, 0) / n : 0;
  const sd = n ? Math.sqrt(scores.reduce((a, b) => a + (b - mean) * (b - mean), 0) / n) : 0;
  const sorted = [...scores].sort((a, b) => a - b);
  const median = n ? (n % 2 ? sorted[(n - 1) / 2] : (sorted[n / 2 - 1] + sorted[n / 2]) / 2) : 0;
  const shareAtLeast: Record<string, number> = {};
  for (const t of thresholds) shareAtLeast[String(t)] = n ? scores.filter((s) => s >= t).length / n : 0;
  return { count: n, mean, sd, median, max: n ? sorted[n - 1] : 0, shareAtLeast, flagged, flaggedBy };
}

/** The first `count` generation-0 candidates of a run with these parameters and seed. */
export function randomCreatures(params: EvolutionParams, seed: number, count: number, m: KernelMath): Genome[] {
  const priors = priorsFor(params);
  return Array.from({ length: count }, (_, i) => randomCandidate(seed, i, m, priors));
}

/** Scores genomes through an evaluator; results in genome order. */
export async function evaluateAllOrdered(evaluator: Evaluator, genomes: readonly Genome[], params: EvaluationParams): Promise<EvaluationResult[]> {
  const out: EvaluationResult[] = new Array(genomes.length);
  await evaluator.map(
    genomes.map((genome, i) => ({ key: `stats:${i}`, genome, params })),
    (o) => {
      out[Number(o.key.slice(6))] = o.result;
    },
  );
  return out;
}

export function statsOf(results: readonly { fitness: number; flags: readonly string[] }[]): ScoreStats {
  const flaggedBy: Record<string, number> = {};
  for (const r of results) for (const f of new Set(r.flags)) flaggedBy[f] = (flaggedBy[f] ?? 0) + 1;
  return scoreStats(
    results.map((r) => r.fitness),
    results.filter((r) => r.flags.length > 0).length,
    STATS_THRESHOLDS,
    Object.fromEntries(Object.entries(flaggedBy).sort(([a], [b]) => (a < b ? -1 : 1))),
  );
}

export async function randomStats(
  evaluator: Evaluator,
  params: EvolutionParams,
  opts: { seed: number; count: number; generation: number; kernel: KernelMath },
): Promise<{ stats: ScoreStats; results: EvaluationResult[] }> {
  const genomes = randomCreatures(params, opts.seed, opts.count, opts.kernel);
  const results = await evaluateAllOrdered(evaluator, genomes, evaluationParamsFor(params, opts.generation));
  return { stats: statsOf(results), results };
}
