/**
 * The one seam every evaluation goes through: a batch of jobs in, a stream of
 * results out. The local worker pool (./pool.ts) implements it, InlineEvaluator
 * below does for tests and tiny runs, and the BullMQ queue (./queue.ts) does
 * across machines, its workers through a local pool.
 *
 * Every pool thread runs BatchedEvaluation: its jobs are evaluated several
 * creatures per Rapier world (shared/world-batch.ts), each to the same bits as
 * evaluate() alone, which is what InlineEvaluator and the browser run.
 */
import type { Genome } from '../shared/genome.ts';
import type { EvaluationParams } from '../shared/params.ts';
import { type EvaluationResult, type SimulationOptions, evaluate, unscoredResult } from '../shared/simulate.ts';
import { WorldBatcher } from '../shared/world-batch.ts';
import { loadNodeEngineFor } from './node-engine.ts';

/**
 * Creatures at once per Rapier world in a pool thread, chosen by measurement
 * (docs/PERFORMANCE.md, "Batched evaluation"; at most MAX_CREATURES_PER_WORLD).
 * UPRIGHT_PER_WORLD overrides it (1 turns batching off), e.g. for benchmarks.
 */
export const DEFAULT_PER_WORLD = 8;

export function perWorldSetting(env: string | undefined = process.env.UPRIGHT_PER_WORLD): number {
  if (env === undefined || env === '') return DEFAULT_PER_WORLD;
  const n = Number(env);
  if (!Number.isInteger(n) || n < 1 || n > 15) throw new Error(`UPRIGHT_PER_WORLD must be an integer from 1 to 15, got ${JSON.stringify(env)}`);
  return n;
}

export interface EvalJob {
  /** Unique within a map() call, e.g. "run:gen:index:try". */
  key: string;
  genome: Genome;
  params: EvaluationParams;
  /** E.g. screening's early stop; passed on to evaluate(). */
  options?: SimulationOptions;
}

export interface EvalOutcome {
  key: string;
  result: EvaluationResult;
  /** Evaluations started for this job: 1, or 2 after a crash or hang. */
  attempts: number;
}

export interface Evaluator {
  /**
   * Evaluates every job; calls onResult as each finishes (any order, one call
   * at a time: an async onResult is awaited before the next call); resolves
   * when all are done and every onResult has returned. Never rejects because
   * of one job: a job that fails twice comes back as a flagged result.
   *
   * Abort is not an error: jobs not yet started are dropped, running ones
   * finish (a failed one is not retried) and are still reported, then map
   * resolves; the caller tells a complete batch from an aborted one by
   * signal.aborted. map rejects only when onResult throws (with that error:
   * onResult is not called again and the remaining jobs are dropped) or when
   * the evaluator is closed under it.
   */
  map(jobs: readonly EvalJob[], onResult: (o: EvalOutcome) => void | Promise<void>, signal?: AbortSignal): Promise<void>;
  /** How many jobs run at once. */
  readonly concurrency: number;
  close(): Promise<void>;
}

/** Jobs may fail this many times before they are given up as failedResult(). */
export const MAX_ATTEMPTS = 2;

/** The result given to a job whose evaluation crashed or hung twice: score 0, flag 'evaluation-error', the reason in notes. */
export function failedResult(params: EvaluationParams, reason: string): EvaluationResult {
  return unscoredResult(params, 'evaluation-error', [reason]);
}

/** Evaluates jobs one at a time in the calling thread, each in a world of its own, loading one engine per Rapier build (and ODE) on first use. */
export function localEvaluation(): (job: EvalJob) => Promise<EvaluationResult> {
  return async ({ genome, params, options }) => evaluate(await loadNodeEngineFor(params.sim), genome, params, options);
}


/**
 * What each pool thread runs: jobs come in one at a time and are evaluated
 * perWorld per Rapier world, a world's free slot taking the next job as a
 * creature ends; onResult gets each result as its creature ends, with how
 * many creatures shared its world. The stepping runs in slices of sliceMs
 * between turns of the event loop, so new jobs arrive while it runs.
 * Errors are not caught: they end the thread (the pool retries its jobs).
 */
export class BatchedEvaluation<T> {
  private readonly batcher: WorldBatcher<T>;
  private scheduled = false;

  constructor(
    readonly perWorld: number,
    onResult: (tag: T, result: EvaluationResult, shared: number) => void,
    private readonly sliceMs = 20,
  ) {
    this.batcher = new WorldBatcher<T>((tag, result, info) => onResult(tag, result, info.shared), { perWorld });
  }

  /** Queues a job; alone: in a world of its own (a retry, so that a creature that crashes its world cannot take others with it twice). */
  async add(tag: T, { genome, params, options }: EvalJob, alone = false): Promise<void> {
    const engine = await loadNodeEngineFor(params.sim);
    this.batcher.add(engine, { genome, params, options, tag }, alone);
    this.schedule();
  }

  private schedule(): void {
    if (this.scheduled) return;
    this.scheduled = true;
    setImmediate(() => {
      this.scheduled = false;
      if (this.batcher.run(this.sliceMs)) this.schedule();
    });
  }
}

/** Evaluates one job at a time in the calling thread: for tests and tiny runs. It cannot survive a hang or a process.exit. */
export class InlineEvaluator implements Evaluator {
  readonly concurrency = 1;
  private readonly run = localEvaluation();

  async map(jobs: readonly EvalJob[], onResult: (o: EvalOutcome) => void | Promise<void>, signal?: AbortSignal): Promise<void> {
    for (const job of jobs) {
      // evaluate() is synchronous: yield so that an abort (or anything else queued) can run between jobs.
      await new Promise((resolve) => setImmediate(resolve));
      if (signal?.aborted) return;
      const reasons: string[] = [];
      let attempts = 0;
      let result: EvaluationResult | undefined;
      while (!result) {
        attempts++;
        try {
          result = await this.run(job);
        } catch (e) {
          reasons.push(`attempt ${attempts}: evaluation threw: ${String(e)}`);
          if (attempts === MAX_ATTEMPTS) result = failedResult(job.params, reasons.join('; '));
        }
      }
      await onResult({ key: job.key, result, attempts });
    }
  }

  async close(): Promise<void> {}
}
