/**
 * Runs (and resumes) an evolution: generation 0, then each generation bred
 * from the last, every creature archived as soon as it is scored. The
 * archive is the state: a halted run resumes by recomputing, from seed and
 * parameters, exactly the creatures that are missing.
 */
import type { Archive, CreatureRecord } from './archive.ts';
import type { EvalJob, EvalOutcome, Evaluator } from './evaluator.ts';
import type { Kernel } from '../shared/kernel.ts';
import type { EvaluationResult } from '../shared/simulate.ts';
import type { Genome } from '../shared/genome.ts';
import {
  type Child,
  type EvolutionParams,
  breed,
  evaluationParamsFor,
  priorsFor,
  randomCandidate,
} from '../shared/evolution.ts';
import { Sampler, betaFor, boltzmannProbabilities, eliteIndices, mean, sd } from '../shared/selection.ts';

export type Progress =
  | { runId: number; phase: 'screening'; generation: 0; tried: number; accepted: number; target: number; etaSeconds: number | null }
  | {
      runId: number;
      phase: 'generation';
      generation: number;
      evaluated: number;
      target: number;
      best: number | null;
      mean: number | null;
      etaSeconds: number | null;
    }
  | { runId: number; phase: 'generation-done'; generation: number; best: number; mean: number; sd: number };

export interface EvolveOptions {
  archive: Archive;
  evaluator: Evaluator;
  kernel: Kernel;
  runId: number;
  onProgress?: (p: Progress) => void;
  signal?: AbortSignal;
}

export interface EvolveSummary {
  runId: number;
  generations: number;
  best: { id: number; generation: number; fitness: number } | null;
  status: 'finished' | 'paused';
}

/** A creature scored but not yet accepted counts as accepted when it scores at least f_min, unflagged. */
const passes = (r: EvaluationResult, minScore: number) => r.flags.length === 0 && r.fitness >= minScore;

class Eta {
  private readonly t0 = performance.now();
  constructor(private readonly startDone: number) {}
  seconds(done: number, total: number): number | null {
    const rate = (done - this.startDone) / ((performance.now() - this.t0) / 1000);
    return rate > 0 ? (total - done) / rate : null;
  }
}

function creatureInput(runId: number, generation: number, index: number, child: Child, r: EvaluationResult, attempts: number) {
  return {
    runId,
    generation,
    index,
    genome: child.genome,
    fitness: r.fitness,
    area: r.area,
    damage: r.damage,
    steps: r.steps,
    simSeconds: r.simSeconds,
    limbs: r.limbs,
    gait: r.gait,
    flags: r.flags,
    // Every creature scored on a later attempt says so, a guard-flagged one too ('fell', 'joint-failure', ...);
    // an evaluation-error is the attempts themselves, and its notes already give each one's reason.
    notes: attempts > 1 && !r.flags.includes('evaluation-error') ? [...r.notes, `evaluated on attempt ${attempts}`] : r.notes,
    parentA: child.parentA,
    parentB: child.parentB,
    operator: child.operator,
    elite: child.elite,
    geneShareA: child.shareA,
    tries: child.tries,
  };
}

export function runParams(archive: Archive, runId: number): { params: EvolutionParams; seed: number } {
  const run = archive.getRun(runId);
  if (!run) throw new Error(`no run ${runId} in the archive`);
  return { params: run.params, seed: run.seed };
}

export async function evolve(o: EvolveOptions): Promise<EvolveSummary> {
  const { archive, runId } = o;
  const { params, seed } = runParams(archive, runId);
  archive.setRunStatus(runId, 'running');
  for (let g = 0; g <= params.generations; g++) {
    if (archive.generationStats(runId).find((s) => s.generation === g)?.complete) continue;
    const done = g === 0 ? await generationZero(o, params, seed) : await generation(o, params, seed, g);
    if (!done) {
      archive.setRunStatus(runId, 'paused');
      return summary(archive, runId, 'paused');
    }
  }
  archive.setRunStatus(runId, 'finished');
  return summary(archive, runId, 'finished');
}

function summary(archive: Archive, runId: number, status: EvolveSummary['status']): EvolveSummary {
  const stats = archive.generationStats(runId).filter((s) => s.complete);
  let best: EvolveSummary['best'] = null;
  for (const s of stats) {
    if (s.bestCreatureId !== null && (best === null || s.best > best.fitness)) best = { id: s.bestCreatureId, generation: s.generation, fitness: s.best };
  }
  return { runId, generations: stats.length, best, status };
}

function finishGeneration(o: EvolveOptions, params: EvolutionParams, g: number, extra: { screeningTries: number | null; screeningMean: number | null; screeningSd: number | null }) {
  const { archive, runId } = o;
  const creatures = archive.creaturesOf(runId, g);
  const fitness = creatures.map((c) => c.fitness);
  const sds = archive
    .generationStats(runId)
    .filter((s) => s.generation < g)
    .sort((a, b) => a.generation - b.generation)
    .map((s) => s.sd);
  sds.push(sd(fitness));
  const bestIndex = eliteIndices(fitness, 1)[0];
  const stats = {
    runId,
    generation: g,
    evaluated: creatures.length,
    mean: mean(fitness),
    sd: sd(fitness),
    best: fitness[bestIndex],
    bestCreatureId: creatures[bestIndex].id,
    // β that will select parents from this generation
    beta: betaFor(params.selection, g, sds),
    ...extra,
    complete: true,
  };
  archive.putGenerationStats(stats);
  o.onProgress?.({ runId, phase: 'generation-done', generation: g, best: stats.best, mean: stats.mean, sd: stats.sd });
}

/** Evaluates jobs through the evaluator, stopping early (false) when the run is asked to pause. */
async function evaluateAll(o: EvolveOptions, jobs: EvalJob[], onResult: (x: EvalOutcome) => void, signal: AbortSignal | undefined = o.signal): Promise<boolean> {
  if (jobs.length === 0) return true;
  await o.evaluator.map(jobs, onResult, signal);
  return !o.signal?.aborted;
}

/**
 * Screening tries per evaluation slot in one batch. Between batches the pool
 * drains: with 8 a slot (128 tries of ODE creatures on two threads), one of
 * the two threads stood idle ≈ 11% of the time (docs/PERFORMANCE.md,
 * "Screening batches"). A batch that reaches N acceptances is cut short, so a
 * long one wastes nothing at the end.
 */
export const SCREENING_TRIES_PER_SLOT = 64;

async function generationZero(o: EvolveOptions, params: EvolutionParams, seed: number): Promise<boolean> {
  const { archive, runId, kernel } = o;
  const N = params.population;
  const evalParams = evaluationParamsFor(params, 0);
  const random = (t: number): Child => ({
    genome: randomCandidate(seed, t, kernel, priorsFor(params)),
    parentA: null,
    parentB: null,
    operator: 'random',
    elite: false,
    shareA: null,
    tries: t + 1,
  });

  if (params.minScore === null) return fillGeneration(o, params, 0, (i) => ({ ...random(i), tries: 1 }));

  // Screening: tries are committed in try order, so which creatures are accepted
  // (and at which index) does not depend on how the batch was scheduled.
  const minScore = params.minScore;
  let accepted = archive.countCreatures(runId, 0);
  let nextTry = archive.screeningCount(runId);
  const batchSize = Math.max(8, o.evaluator.concurrency * SCREENING_TRIES_PER_SLOT);
  const eta = new Eta(accepted);
  while (accepted < N) {
    if (nextTry >= params.maxScreeningTries) {
      throw new Error(`generation 0 screening reached ${params.maxScreeningTries} tries with ${accepted} of ${N} accepted (minScore ${minScore})`);
    }
    const batch: { t: number; child: Child }[] = [];
    for (let t = nextTry; t < Math.min(nextTry + batchSize, params.maxScreeningTries); t++) batch.push({ t, child: random(t) });
    // the batch stops when the N-th creature is accepted; a pause stops it too (o.signal)
    const enough = new AbortController();
    const signal = o.signal ? AbortSignal.any([o.signal, enough.signal]) : enough.signal;
    const results = new Map<number, { result: EvaluationResult; attempts: number }>();
    let committed = nextTry;
    const commitReady = () => {
      // commit the longest prefix of finished tries, in order
      while (accepted < N && results.has(committed)) {
        const { result, attempts } = results.get(committed)!;
        results.delete(committed);
        const { child } = batch[committed - nextTry];
        archive.transaction(() => {
          if (passes(result, minScore)) archive.insertCreature(creatureInput(runId, 0, accepted, child, result, attempts));
          archive.addScreeningTry(runId, committed, result.fitness, result.flags.length > 0);
        });
        if (passes(result, minScore)) accepted++;
        committed++;
      }
      if (accepted >= N) enough.abort();
    };
    const ok = await evaluateAll(
      o,
      batch.map(({ t, child }) => ({
        key: `${runId}:0:try${t}`,
        genome: child.genome,
        params: evalParams,
        ...(params.screeningEarlyStopSeconds === null
          ? {}
          : { options: { earlyStopBelowSeconds: params.screeningEarlyStopSeconds, earlyStopMinScore: minScore } }),
      })),
      ({ key, result, attempts }) => {
        results.set(Number(key.slice(key.lastIndexOf('try') + 3)), { result, attempts });
        commitReady();
        o.onProgress?.({ runId, phase: 'screening', generation: 0, tried: committed, accepted, target: N, etaSeconds: eta.seconds(accepted, N) });
      },
      signal,
    );
    if (!ok) return false;
    nextTry = committed;
  }
  const s = archive.screeningStats(runId);
  finishGeneration(o, params, 0, { screeningTries: s.tries, screeningMean: s.mean, screeningSd: s.sd });
  return true;
}

/**
 * Evaluates and archives the creatures of generation g that are not in the
 * archive yet (all of them, or what a halted run left), then its statistics.
 */
async function fillGeneration(o: EvolveOptions, params: EvolutionParams, g: number, childAt: (index: number) => Child): Promise<boolean> {
  const { archive, runId } = o;
  const N = params.population;
  const evalParams = evaluationParamsFor(params, g);
  const existing = archive.creaturesOf(runId, g);
  const have = new Set(existing.map((c) => c.index));
  const pending = new Map<string, { index: number; child: Child }>();
  const jobs: EvalJob[] = [];
  for (let i = 0; i < N; i++) {
    if (have.has(i)) continue;
    const child = childAt(i);
    const key = `${runId}:${g}:${i}`;
    pending.set(key, { index: i, child });
    jobs.push({ key, genome: child.genome, params: evalParams });
  }
  // progress covers the whole generation, including creatures archived before a resume
  let evaluated = have.size;
  let best: number | null = existing.length ? Math.max(...existing.map((c) => c.fitness)) : null;
  let sum = existing.reduce((a, c) => a + c.fitness, 0);
  const eta = new Eta(evaluated);
  const ok = await evaluateAll(o, jobs, ({ key, result, attempts }) => {
    const { index, child } = pending.get(key)!;
    archive.insertCreature(creatureInput(runId, g, index, child, result, attempts));
    evaluated++;
    sum += result.fitness;
    best = best === null ? result.fitness : Math.max(best, result.fitness);
    o.onProgress?.({ runId, phase: 'generation', generation: g, evaluated, target: N, best, mean: sum / evaluated, etaSeconds: eta.seconds(evaluated, N) });
  });
  if (!ok) return false;
  finishGeneration(o, params, g, { screeningTries: null, screeningMean: null, screeningSd: null });
  return true;
}

async function generation(o: EvolveOptions, params: EvolutionParams, seed: number, g: number): Promise<boolean> {
  const { archive, runId, kernel } = o;
  const N = params.population;
  const prev: CreatureRecord[] = archive.creaturesOf(runId, g - 1);
  if (prev.length !== N) throw new Error(`generation ${g - 1} of run ${runId} has ${prev.length} creatures, expected ${N}`);
  const prevStats = archive.generationStats(runId).find((s) => s.generation === g - 1);
  if (!prevStats?.complete || prevStats.beta === null) throw new Error(`generation ${g - 1} of run ${runId} is not complete`);
  const fitness = prev.map((c) => c.fitness);
  const sampler = new Sampler(boltzmannProbabilities(fitness, prevStats.beta, kernel));
  const elites = eliteIndices(fitness, params.elite);
  const parents = prev.map((c) => ({ id: c.id, genome: c.genome as Genome }));
  return fillGeneration(o, params, g, (i) => breed(params, seed, g, i, parents, sampler, elites, kernel));
}
