/**
 * Gait classes for the dashboard (GET /api/creatures/:id/gait): a creature's
 * class needs a replay (shared/gait.ts), ~0.1–2 s of CPU, so it is computed
 * on demand, off the event loop, in a worker pool of its own (one thread by
 * default, started on the first request; separate from the evolution's pool
 * so a class does not wait behind a generation), and cached in memory by
 * creature id (a creature's genome and parameters never change).
 *
 * The worker side is ./gait-worker.ts: it answers the pool's EvalJob with
 * the replay's EvaluationResult carrying the gait figures as an extra field,
 * so the pool's crash and timeout handling applies as it is.
 */
import type { Engine } from '../shared/engine.ts';
import { GaitAccumulator, type GaitSummary } from '../shared/gait.ts';
import type { Genome } from '../shared/genome.ts';
import type { EvaluationParams } from '../shared/params.ts';
import { type EvaluationResult, InvalidBodyError, Simulation, unscoredResult } from '../shared/simulate.ts';
import type { EvalJob, Evaluator } from './evaluator.ts';
import { DomainError } from './errors.ts';
import { WorkerPool } from './pool.ts';

export interface GaitMeasure {
  /** Null when the creature cannot be simulated. */
  gait: GaitSummary | null;
  /** Why there is no class. */
  note?: string;
}

/** The replay's result with the gait figures: what a gait worker answers. */
export type GaitEvaluation = EvaluationResult & { gaitMeasure?: GaitMeasure };

/** Replays the creature as scored, feeding the gait accumulator every step. */
export function measureGait(engine: Engine, genome: Genome, params: EvaluationParams): GaitEvaluation {
  let sim: Simulation;
  try {
    sim = new Simulation(engine, genome, params);
  } catch (e) {
    if (!(e instanceof InvalidBodyError)) throw e;
    const note = `its body fails the quality checks: ${e.problems.map((p) => p.message).join('; ')}`;
    return { ...unscoredResult(params, 'invalid-body', [note]), gaitMeasure: { gait: null, note } };
  }
  try {
    const gait = GaitAccumulator.for(sim);
    do gait.observe(sim);
    while (sim.step());
    return { ...sim.result(), gaitMeasure: { gait: gait.summary() } };
  } finally {
    sim.dispose();
  }
}

/** What the endpoint answers (creatureGaitSchema in shared/api.ts). */
export interface CreatureGait {
  creature: number;
  gait: GaitSummary | null;
  /** The replayed fitness equals the archived one (null: no class, nothing replayed). */
  verified: boolean | null;
  note?: string;
}

/** Too many classes are being computed, or the server is closing: try again later ('unavailable'). */
export class GaitBusyError extends DomainError {
  constructor(message: string) {
    super('unavailable', message);
  }
}

export interface GaitServiceOptions {
  /** The evaluator to run gait jobs on; it must answer as ./gait-worker.ts does. Default: a WorkerPool of `workers` gait workers, started on first use. */
  evaluator?: Evaluator;
  /** Gait worker threads (default 1). */
  workers?: number;
  /** Classes kept in memory (default 20,000; the oldest go first). */
  maxCached?: number;
  /** Classes being computed or waiting at once; more is a GaitBusyError (default 16). */
  maxPending?: number;
}

const GAIT_WORKER = new URL('./gait-worker.ts', import.meta.url);

export class GaitService {
  private readonly cache = new Map<number, CreatureGait>();
  private readonly pending = new Map<number, Promise<CreatureGait>>();
  private evaluator: Promise<Evaluator> | null = null;
  private closed = false;
  private readonly maxCached: number;
  private readonly maxPending: number;

  constructor(private readonly o: GaitServiceOptions = {}) {
    this.maxCached = o.maxCached ?? 20_000;
    this.maxPending = o.maxPending ?? 16;
  }

  /** Cached, or computed now (one computation per creature however many ask). */
  gaitOf(c: { id: number; genome: Genome; fitness: number }, params: EvaluationParams): Promise<CreatureGait> {
    const hit = this.cache.get(c.id);
    if (hit) return Promise.resolve(hit);
    const running = this.pending.get(c.id);
    if (running) return running;
    if (this.closed) return Promise.reject(new Error('the gait service is closed'));
    if (this.pending.size >= this.maxPending) throw new GaitBusyError(`${this.pending.size} gait classes are being computed; try again shortly`);
    const p = this.compute(c, params).finally(() => this.pending.delete(c.id));
    this.pending.set(c.id, p);
    return p;
  }

  private async compute(c: { id: number; genome: Genome; fitness: number }, params: EvaluationParams): Promise<CreatureGait> {
    const evaluator = await this.evaluatorNow();
    let result: GaitEvaluation | undefined;
    const job: EvalJob = { key: `gait:${c.id}`, genome: c.genome, params };
    try {
      await evaluator.map([job], (o) => {
        result = o.result as GaitEvaluation;
      });
    } catch (e) {
      if (this.closed) throw new GaitBusyError('the server is shutting down');
      throw e;
    }
    if (!result) throw new Error(`the gait of creature ${c.id} was not computed`);
    const m = result.gaitMeasure;
    const answer: CreatureGait = m?.gait
      ? { creature: c.id, gait: m.gait, verified: result.fitness === c.fitness }
      : { creature: c.id, gait: null, verified: null, note: m?.note ?? `the replay failed${result.notes.length ? `: ${result.notes.join('; ')}` : ''}` };
    // a failed worker is not remembered: the next request tries again
    if (m) {
      this.cache.set(c.id, answer);
      if (this.cache.size > this.maxCached) this.cache.delete(this.cache.keys().next().value!);
    }
    return answer;
  }

  private evaluatorNow(): Promise<Evaluator> {
    if (this.o.evaluator) return Promise.resolve(this.o.evaluator);
    if (!this.evaluator) {
      const created = WorkerPool.create({ workers: this.o.workers ?? 1, workerUrl: GAIT_WORKER });
      this.evaluator = created;
      // a pool that failed to start is not kept: the next request tries again
      created.catch(() => {
        if (this.evaluator === created) this.evaluator = null;
      });
    }
    return this.evaluator;
  }

  async close(): Promise<void> {
    this.closed = true;
    const e = this.evaluator;
    this.evaluator = null;
    if (e && !this.o.evaluator) await (await e.catch(() => null))?.close();
  }
}
