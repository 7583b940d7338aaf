/**
 * A local pool of worker threads behind the Evaluator seam (./evaluator.ts).
 *
 * Each worker runs ./eval-worker.ts, loads its own engine per Rapier build and
 * evaluates one job at a time. A worker that crashes (throws, exits, runs out
 * of memory) or exceeds the job's timeout is terminated and replaced by a
 * fresh one, since a trapped WASM instance or a hung loop cannot be trusted
 * again; its job is retried once, then given up as failedResult().
 *
 * Both ends of the thread protocol live in this file (serveJobs is the worker
 * side), so they cannot drift apart.
 */
import { availableParallelism } from 'node:os';
import { Worker, parentPort } from 'node:worker_threads';
import { scheduleFor } from '../shared/params.ts';
import type { EvaluationResult } from '../shared/simulate.ts';
import { type EvalJob, type EvalOutcome, type Evaluator, MAX_ATTEMPTS, failedResult } from './evaluator.ts';
import { Batch } from './batch.ts';

/** Worker → pool. The pool → worker message is the EvalJob itself; both are structured-cloned plain objects. */
type FromWorker = { type: 'ready' } | { type: 'result'; result: EvaluationResult };

export interface WorkerPoolOptions {
  /** Worker threads, i.e. jobs at once (default: os.availableParallelism()). */
  workers?: number;
  /** How long one attempt at a job may take before its worker is killed (default: defaultJobTimeoutMs). */
  jobTimeoutMs?: (job: EvalJob) => number;
  /** For tests: another worker script, which must call serveJobs(). */
  workerUrl?: URL;
}

/** Generous: a real evaluation runs far faster than this, so only a hang reaches it. Includes a fresh worker's start-up. */
export function defaultJobTimeoutMs(job: EvalJob): number {
  return 30_000 + 20_000 * scheduleFor(job.params.fitness, job.params.generation).seconds;
}

/**
 * Worker side: answers each job the pool posts with handle(job)'s result.
 * Errors are deliberately not caught: the worker dies of them, and the pool
 * replaces it and retries the job elsewhere.
 */
export function serveJobs(handle: (job: EvalJob) => EvaluationResult | Promise<EvaluationResult>): void {
  const port = parentPort;
  if (!port) throw new Error('serveJobs() must run in a worker thread');
  port.on('message', async (job: EvalJob) => {
    port.postMessage({ type: 'result', result: await handle(job) } satisfies FromWorker);
  });
  port.postMessage({ type: 'ready' } satisfies FromWorker);
}

const EVAL_WORKER = new URL('./eval-worker.ts', import.meta.url);
// Resolved here because the worker's bootstrap is eval'd code, which would resolve bare names from the cwd.
const TSX_API = import.meta.resolve('tsx/esm/api');

/**
 * Worker threads do not get the parent's tsx loader (in Node 20 not even with
 * execArgv ['--import', 'tsx']: the entry .ts fails with ERR_UNKNOWN_FILE_EXTENSION),
 * so each worker first registers tsx in its own thread, then imports the script.
 * This works the same under vitest and under `node --import tsx`.
 */
function bootstrap(script: URL): string {
  return `import(${JSON.stringify(TSX_API)}).then(({ register }) => { register(); return import(${JSON.stringify(script.href)}); });`;
}

/** One map() call: the shared bookkeeping, and how many of its jobs are not yet reported (or dropped). */
interface Run {
  batch: Batch;
  outstanding: number;
}

interface Task {
  job: EvalJob;
  run: Run;
  /** Why each earlier attempt failed. */
  failures: string[];
}

interface Slot {
  worker: Worker;
  task: Task | null;
  timer?: NodeJS.Timeout;
  ready: Promise<void>;
  markReady: (error?: Error) => void;
}

export class WorkerPool implements Evaluator {
  private readonly slots = new Set<Slot>();
  private readonly queue: Task[] = [];
  private readonly runs = new Set<Run>();
  /** Terminations in progress, so close() can wait for every thread to be gone. */
  private readonly exits = new Set<Promise<unknown>>();
  private closed = false;

  private constructor(
    readonly concurrency: number,
    private readonly timeoutMs: (job: EvalJob) => number,
    private readonly script: URL,
  ) {}

  static async create(opts: WorkerPoolOptions = {}): Promise<WorkerPool> {
    const n = opts.workers ?? availableParallelism();
    if (!Number.isInteger(n) || n < 1) throw new Error(`workers must be a positive integer, got ${n}`);
    const pool = new WorkerPool(n, opts.jobTimeoutMs ?? defaultJobTimeoutMs, opts.workerUrl ?? EVAL_WORKER);
    // Start every worker now and wait until each has loaded its script, so a broken
    // setup fails here instead of as a run of flagged jobs.
    try {
      await Promise.all(Array.from({ length: n }, () => pool.spawn().ready));
    } catch (e) {
      await pool.close();
      throw e;
    }
    return pool;
  }

  map(jobs: readonly EvalJob[], onResult: (o: EvalOutcome) => void | Promise<void>, signal?: AbortSignal): Promise<void> {
    if (this.closed) return Promise.reject(new Error('WorkerPool is closed'));
    if (!jobs.length || signal?.aborted) return Promise.resolve();
    const run: Run = {
      outstanding: jobs.length,
      batch: new Batch(onResult, signal, { stop: () => this.dropQueued(run), settled: () => this.runs.delete(run) }),
    };
    this.runs.add(run);
    for (const job of jobs) this.queue.push({ job, run, failures: [] });
    this.pump();
    return run.batch.promise;
  }

  async close(): Promise<void> {
    this.closed = true;
    this.queue.length = 0;
    for (const slot of this.slots) this.retire(slot);
    // Every job not yet reported is dropped with its worker, so every map() settles now.
    for (const run of this.runs) {
      run.batch.abandon(new Error('WorkerPool closed'));
      this.drop(run, run.outstanding);
    }
    await Promise.all(this.exits);
  }

  private spawn(): Slot {
    const worker = new Worker(bootstrap(this.script), { eval: true });
    let markReady!: (error?: Error) => void;
    const ready = new Promise<void>((resolve, reject) => (markReady = (e) => (e ? reject(e) : resolve())));
    ready.catch(() => {}); // only create() waits for it; a replacement's failure is handled by fail()
    const slot: Slot = { worker, task: null, ready, markReady };
    worker.on('message', (m: FromWorker) => (m.type === 'ready' ? markReady() : this.finish(slot, m.result)));
    worker.on('error', (e) => this.fail(slot, `worker crashed: ${e.message}`));
    worker.on('exit', (code) => this.fail(slot, `worker exited with code ${code}`));
    this.slots.add(slot);
    return slot;
  }

  /** Starts queued jobs on idle workers, in order, spawning replacements up to the pool's size. */
  private pump(): void {
    while (this.queue.length && !this.closed) {
      const slot = [...this.slots].find((s) => !s.task) ?? (this.slots.size < this.concurrency ? this.spawn() : undefined);
      if (!slot) return;
      const task = this.queue.shift()!;
      const ms = this.timeoutMs(task.job);
      slot.task = task;
      slot.timer = setTimeout(() => this.fail(slot, `timed out after ${ms} ms`), ms);
      slot.worker.postMessage(task.job);
    }
  }

  private finish(slot: Slot, result: EvaluationResult): void {
    const task = slot.task;
    if (!task) return;
    clearTimeout(slot.timer);
    slot.task = null;
    this.report(task, { key: task.job.key, result, attempts: task.failures.length + 1 });
    this.pump();
  }

  /** The worker crashed, exited or hung: kill it, and retry its job once on another. */
  private fail(slot: Slot, reason: string): void {
    if (!this.slots.has(slot)) return; // already retired: 'error' is followed by 'exit', a timeout by the termination's 'exit'
    this.retire(slot);
    slot.markReady(new Error(`worker did not start: ${reason}`));
    const task = slot.task;
    if (task) {
      task.failures.push(`attempt ${task.failures.length + 1}: ${reason}`);
      if (task.run.batch.stopped) this.drop(task.run, 1);
      else if (task.failures.length < MAX_ATTEMPTS) this.queue.unshift(task);
      else this.report(task, { key: task.job.key, result: failedResult(task.job.params, task.failures.join('; ')), attempts: task.failures.length });
    }
    this.pump();
  }

  private retire(slot: Slot): void {
    this.slots.delete(slot);
    clearTimeout(slot.timer);
    slot.worker.removeAllListeners();
    slot.worker.on('error', () => {}); // a dying worker may still emit one; unheard it would crash this process
    const exit = slot.worker.terminate();
    this.exits.add(exit);
    void exit.finally(() => this.exits.delete(exit));
  }

  private report(task: Task, outcome: EvalOutcome): void {
    task.run.batch.deliver(outcome);
    this.drop(task.run, 1);
  }

  /** The run stopped: its queued jobs are dropped; running ones finish and are reported, then map() settles. */
  private dropQueued(run: Run): void {
    const kept = this.queue.filter((t) => t.run !== run);
    const dropped = this.queue.length - kept.length;
    this.queue.splice(0, this.queue.length, ...kept);
    this.drop(run, dropped);
  }

  /** Counts n jobs of the run as done; the last one settles it once every onResult has returned. */
  private drop(run: Run, n: number): void {
    if (n === 0) return;
    run.outstanding -= n;
    if (run.outstanding === 0) run.batch.finish();
  }
}
