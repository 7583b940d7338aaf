/**
 * A local pool of worker threads behind the Evaluator seam (./evaluator.ts).
 *
 * Each worker runs ./eval-worker.ts, loads its own engine per Rapier build and
 * evaluates its jobs perWorld creatures per Rapier world (BatchedEvaluation),
 * so each holds up to perWorld + PREFETCH jobs at once: the extra ones fill a
 * world's slot the moment a creature ends. A worker that crashes (throws,
 * exits, runs out of memory) or exceeds a job's timeout is terminated and
 * replaced by a fresh one, since a trapped WASM instance or a hung loop cannot
 * be trusted again; every job it held is retried once, in a world of its own
 * (so a creature that breaks its world cannot take its neighbours down
 * twice), then given up as failedResult().
 *
 * Both ends of the thread protocol live in this file (serveJobs and
 * serveBatchedJobs are the worker side), so they cannot drift apart.
 */
import { availableParallelism } from 'node:os';
import { Worker, parentPort, workerData } from 'node:worker_threads';
import { scheduleFor } from '../shared/params.ts';
import type { EvaluationResult } from '../shared/simulate.ts';
import { BatchedEvaluation, type EvalJob, type EvalOutcome, type Evaluator, MAX_ATTEMPTS, failedResult, perWorldSetting } from './evaluator.ts';
import { Batch } from './batch.ts';

/** Pool → worker, and back; structured-cloned plain objects. `id` is the pool's, unique per job attempt. */
type ToWorker = { type: 'job'; id: number; job: EvalJob; alone: boolean };
type FromWorker = { type: 'ready'; capacity: number } | { type: 'result'; id: number; result: EvaluationResult; shared: number };

/** Jobs a batched worker holds beyond its world's slots, so a slot refills at once when a creature ends. */
export const PREFETCH = 2;

export interface WorkerPoolOptions {
  /** Worker threads (default: os.availableParallelism()). */
  workers?: number;
  /** Creatures per Rapier world in each thread (default: perWorldSetting(), i.e. DEFAULT_PER_WORLD or $UPRIGHT_PER_WORLD). */
  perWorld?: number;
  /** How long one attempt at a job may take before its worker is killed (default: defaultJobTimeoutMs × the jobs a worker holds). */
  jobTimeoutMs?: (job: EvalJob) => number;
  /** For tests: another worker script, which must call serveJobs(). */
  workerUrl?: URL;
}

/** Generous: a real evaluation runs far faster than this, so only a hang reaches it. Includes a fresh worker's start-up. */
export function defaultJobTimeoutMs(job: EvalJob): number {
  return 30_000 + 20_000 * scheduleFor(job.params.fitness, job.params.generation).seconds;
}

/**
 * Worker side, one job at a time: answers each job the pool posts with
 * handle(job)'s result. Errors are deliberately not caught: the worker dies
 * of them, and the pool replaces it and retries the job elsewhere.
 */
export function serveJobs(handle: (job: EvalJob) => EvaluationResult | Promise<EvaluationResult>): void {
  const port = parentPort;
  if (!port) throw new Error('serveJobs() must run in a worker thread');
  port.on('message', async (m: ToWorker) => {
    port.postMessage({ type: 'result', id: m.id, result: await handle(m.job), shared: 1 } satisfies FromWorker);
  });
  port.postMessage({ type: 'ready', capacity: 1 } satisfies FromWorker);
}

/**
 * Worker side, batched: evaluates the jobs the pool posts perWorld per Rapier
 * world (BatchedEvaluation) and holds up to perWorld + PREFETCH at once. The
 * pool passes perWorld as workerData; errors end the worker, as above.
 */
export function serveBatchedJobs(perWorld: number = (workerData as { perWorld?: number } | null)?.perWorld ?? perWorldSetting()): void {
  const port = parentPort;
  if (!port) throw new Error('serveBatchedJobs() must run in a worker thread');
  const evaluation = new BatchedEvaluation<number>(perWorld, (id, result, shared) => {
    port.postMessage({ type: 'result', id, result, shared } satisfies FromWorker);
  });
  port.on('message', (m: ToWorker) => void evaluation.add(m.id, m.job, m.alone));
  port.postMessage({ type: 'ready', capacity: perWorld > 1 ? perWorld + PREFETCH : 1 } satisfies FromWorker);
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

interface Held {
  task: Task;
  timer: NodeJS.Timeout;
}

interface Slot {
  worker: Worker;
  /** The jobs this worker holds, by message id. */
  held: Map<number, Held>;
  /** Jobs it may hold at once: 1 until it says otherwise in its 'ready'. */
  capacity: number;
  ready: Promise<void>;
  markReady: (error?: Error) => void;
}

/** Most creatures that shared a world in the pool's evaluations so far (1: none was batched). */
export interface PoolStats {
  evaluated: number;
  maxShared: number;
}

export class WorkerPool implements Evaluator {
  private readonly slots = new Set<Slot>();
  private readonly queue: Task[] = [];
  private readonly runs = new Set<Run>();
  /** Terminations in progress, so close() can wait for every thread to be gone. */
  private readonly exits = new Set<Promise<unknown>>();
  private closed = false;
  private nextId = 0;
  readonly stats: PoolStats = { evaluated: 0, maxShared: 0 };

  /** Jobs evaluated at once: perWorld per thread (evolve.ts sizes its screening batches by it). */
  readonly concurrency: number;
  /** Jobs the pool hands its threads at once: concurrency, plus PREFETCH per batched thread. */
  readonly capacity: number;

  private constructor(
    readonly workers: number,
    readonly perWorld: number,
    private readonly timeoutMs: ((job: EvalJob) => number) | undefined,
    private readonly script: URL,
  ) {
    this.concurrency = workers * perWorld;
    this.capacity = workers * (perWorld > 1 ? perWorld + PREFETCH : 1);
  }

  static async create(opts: WorkerPoolOptions = {}): Promise<WorkerPool> {
    const n = opts.workers ?? availableParallelism();
    if (!Number.isInteger(n) || n < 1) throw new Error(`workers must be a positive integer, got ${n}`);
    const script = opts.workerUrl ?? EVAL_WORKER;
    // a test's own worker script serves one job at a time
    const perWorld = opts.workerUrl ? 1 : (opts.perWorld ?? perWorldSetting());
    if (!Number.isInteger(perWorld) || perWorld < 1 || perWorld > 15) throw new Error(`perWorld must be an integer from 1 to 15, got ${perWorld}`);
    const pool = new WorkerPool(n, perWorld, opts.jobTimeoutMs, script);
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
    const worker = new Worker(bootstrap(this.script), { eval: true, workerData: { perWorld: this.perWorld } });
    let markReady!: (error?: Error) => void;
    const ready = new Promise<void>((resolve, reject) => (markReady = (e) => (e ? reject(e) : resolve())));
    ready.catch(() => {}); // only create() waits for it; a replacement's failure is handled by fail()
    const slot: Slot = { worker, held: new Map(), capacity: 1, ready, markReady };
    worker.on('message', (m: FromWorker) => {
      if (m.type === 'ready') {
        slot.capacity = Math.max(1, m.capacity);
        markReady();
        this.pump();
      } else this.finish(slot, m.id, m.result, m.shared);
    });
    worker.on('error', (e) => this.fail(slot, `worker crashed: ${e.message}`));
    worker.on('exit', (code) => this.fail(slot, `worker exited with code ${code}`));
    this.slots.add(slot);
    return slot;
  }

  /** Hands queued jobs, in order, to workers with room, spawning replacements up to the pool's size. */
  private pump(): void {
    while (this.queue.length && !this.closed) {
      // the worker holding the fewest jobs, so that a small batch is spread over every thread
      let slot: Slot | undefined;
      for (const s of this.slots) if (s.held.size < s.capacity && (!slot || s.held.size < slot.held.size)) slot = s;
      slot ??= this.slots.size < this.workers ? this.spawn() : undefined;
      if (!slot) return;
      const task = this.queue.shift()!;
      // a batched worker holds several jobs, each taking several times as long as alone
      const ms = this.timeoutMs ? this.timeoutMs(task.job) : defaultJobTimeoutMs(task.job) * (this.perWorld > 1 ? this.perWorld + PREFETCH : 1);
      const id = this.nextId++;
      slot.held.set(id, { task, timer: setTimeout(() => this.fail(slot, `timed out after ${ms} ms`, id), ms) });
      // a retry runs in a world of its own
      slot.worker.postMessage({ type: 'job', id, job: task.job, alone: task.failures.length > 0 } satisfies ToWorker);
    }
  }

  private finish(slot: Slot, id: number, result: EvaluationResult, shared: number): void {
    const held = slot.held.get(id);
    if (!held) return;
    clearTimeout(held.timer);
    slot.held.delete(id);
    this.stats.evaluated++;
    this.stats.maxShared = Math.max(this.stats.maxShared, shared);
    this.report(held.task, { key: held.task.job.key, result, attempts: held.task.failures.length + 1 });
    this.pump();
  }

  /**
   * The worker crashed, exited or hung: kill it, and retry each job it held
   * once on another (culprit: the job that timed out; the others were only
   * in the same thread).
   */
  private fail(slot: Slot, reason: string, culprit?: number): void {
    if (!this.slots.has(slot)) return; // already retired: 'error' is followed by 'exit', a timeout by the termination's 'exit'
    this.retire(slot);
    slot.markReady(new Error(`worker did not start: ${reason}`));
    const retries: Task[] = [];
    for (const [id, { task }] of slot.held) {
      const why = culprit === undefined || id === culprit ? reason : `its worker was ended because another job ${reason}`;
      task.failures.push(`attempt ${task.failures.length + 1}: ${why}`);
      if (task.run.batch.stopped) this.drop(task.run, 1);
      else if (task.failures.length < MAX_ATTEMPTS) retries.push(task);
      else this.report(task, { key: task.job.key, result: failedResult(task.job.params, task.failures.join('; ')), attempts: task.failures.length });
    }
    slot.held.clear();
    this.queue.unshift(...retries);
    this.pump();
  }

  private retire(slot: Slot): void {
    this.slots.delete(slot);
    for (const { timer } of slot.held.values()) clearTimeout(timer);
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
