/**
 * Scale-out: the Evaluator seam (./evaluator.ts) over a BullMQ queue on Redis,
 * so that creatures are evaluated by worker processes on any number of
 * machines (`./bin/upright worker`, ./queue-worker.ts). The coordinator (the
 * `evolve`/`resume` process, which alone writes the archive) enqueues one job
 * per creature and collects the results. docs/scale-out.md says how to run it.
 *
 * - Job ids are deterministic (see jobIdOf), and BullMQ ignores a job whose id
 *   exists, so re-enqueueing after a coordinator restart finds the waiting,
 *   running or completed job instead of starting another. Completed jobs are
 *   kept for a while (keepCompleted) for exactly that; failed ones are removed
 *   at once, so a resumed run tries them afresh, as a local run would.
 * - BullMQ delivers at least once (a worker that loses its lock is replaced
 *   while it may still finish), and results come both from QueueEvents and
 *   from a periodic sweep of job states (which also re-adds jobs that vanished
 *   and survives missed events): each map() reports a job once, the first time
 *   its result is seen, and ignores the rest.
 * - Both ends of the wire format live here, so they cannot drift apart.
 */
import { createHash } from 'node:crypto';
import { hostname } from 'node:os';
import { Queue, QueueEvents } from 'bullmq';
import type { EvaluationResult } from '../shared/simulate.ts';
import { DEFAULT_PER_WORLD, type EvalJob, type EvalOutcome, type Evaluator, MAX_ATTEMPTS, failedResult } from './evaluator.ts';
import { Batch } from './batch.ts';

export const DEFAULT_QUEUE = 'upright';

/** A queue job's data: the EvalJob in wire form, its key repeated for people reading the queue with redis-cli. */
export interface QueueJobData {
  key: string;
  job: string;
}

/** What a worker returns, in wire form. */
export interface QueueJobResult {
  result: EvaluationResult;
  attempts: number;
}

/**
 * JSON, except that -0, NaN and ±Infinity survive: plain JSON turns them into
 * 0 and null, where the local pool's structured clone keeps them, and a
 * genome or a result must not depend on who evaluated it.
 */
export function toWire(value: unknown): string {
  return JSON.stringify(value, (_key, v: unknown) =>
    typeof v === 'number' && (!Number.isFinite(v) || Object.is(v, -0)) ? { $num: Object.is(v, -0) ? '-0' : String(v) } : v,
  );
}

export function fromWire<T>(text: string): T {
  return JSON.parse(text, (_key, v: unknown) =>
    v !== null && typeof v === 'object' && typeof (v as { $num?: unknown }).$num === 'string' ? Number((v as { $num: string }).$num) : v,
  ) as T;
}

/**
 * The BullMQ job id of an EvalJob: its key (BullMQ reserves ":") and a digest
 * of what is evaluated. With the digest an id names one evaluation on any
 * Redis: two archives may both have a run 1 with a creature "1:0:3", and
 * since evaluation is deterministic a completed job with the same id holds
 * the very result the coordinator would get by running it again.
 */
export function jobIdOf(job: EvalJob): string {
  const digest = createHash('sha256')
    .update(toWire([job.genome, job.params, job.options ?? null]))
    .digest('hex')
    .slice(0, 16);
  return `${job.key.replaceAll(':', '.')}.${digest}`;
}

/** A worker process's BullMQ name, "<host>-<pid>-<threads>t": the coordinator reads the thread count back from CLIENT LIST. */
export function workerName(threads: number): string {
  return `${hostname()}-${process.pid}-${threads}t`.replace(/\s/g, '_');
}

export interface WorkerCount {
  /** Worker processes connected to the queue; null when Redis will not list its clients (CLIENT LIST disabled). */
  workers: number | null;
  /** Their evaluation threads in all. */
  threads: number;
  names: string[];
}

export async function countWorkers(queue: Queue): Promise<WorkerCount> {
  const clients = await queue.getWorkers();
  if (clients.some((c) => !c.rawname)) return { workers: null, threads: 0, names: [] };
  const names = clients.map((c) => c.rawname.slice(c.rawname.indexOf(':w:') + 3));
  const threads = names.reduce((n, name) => n + Number(/-(\d+)t$/.exec(name)?.[1] ?? 1), 0);
  return { workers: names.length, threads, names };
}

/** What a coordinator knows about its queue, for progress lines. */
export interface QueueStatus extends Omit<WorkerCount, 'names'> {
  /** Jobs this coordinator waits for. */
  pending: number;
  /** The last Redis error, until a request succeeds again. */
  error: string | null;
  /** When the current run of errors began (ms since 1970); null while there is none. */
  errorSince: number | null;
}

export interface QueueEvaluatorOptions {
  /** redis:// or rediss:// (TLS), with user, password and database as usual. */
  url: string;
  queueName?: string;
  /** How often job states are swept and workers counted (default 2000 ms). */
  pollMs?: number;
  /** How long completed jobs stay in Redis for a restarted coordinator to find (default: 1 day, at most 10,000 jobs). */
  keepCompleted?: { ageSeconds: number; count: number };
  /** How long create() waits for Redis (default 10 s). */
  connectTimeoutMs?: number;
  onStatus?: (s: QueueStatus) => void;
}

/** One map() call: the shared bookkeeping, and its jobs not yet reported or dropped, by BullMQ job id. */
interface Run {
  batch: Batch;
  jobs: Map<string, EvalJob>;
}

/** How long close() waits for Redis before it drops the connections. */
const CLOSE_WAIT_MS = 5000;

/** Whether p settles within ms (p itself is left running). */
async function settlesWithin(p: Promise<unknown>, ms: number): Promise<boolean> {
  let timer: NodeJS.Timeout | undefined;
  try {
    return await Promise.race([p.then(() => true), new Promise<boolean>((r) => (timer = setTimeout(() => r(false), ms)))]);
  } finally {
    clearTimeout(timer);
  }
}

async function withTimeout<T>(p: Promise<T>, ms: number, what: string): Promise<T> {
  let timer: NodeJS.Timeout | undefined;
  try {
    return await Promise.race([p, new Promise<never>((_, reject) => (timer = setTimeout(() => reject(new Error(what)), ms)))]);
  } finally {
    clearTimeout(timer);
  }
}

/** The URL without its password, for messages. */
export function redactUrl(url: string): string {
  try {
    const u = new URL(url);
    if (u.password) u.password = '***';
    return u.toString();
  } catch {
    return '(unparsable URL)';
  }
}

export class QueueEvaluator implements Evaluator {
  private readonly runs = new Set<Run>();
  private status: QueueStatus = { workers: null, threads: 0, pending: 0, error: null, errorSince: null };
  private timer?: NodeJS.Timeout;
  private sweeping: Promise<void> | null = null;
  private sweepAgain = false;
  private closed = false;

  private constructor(
    private readonly queue: Queue<QueueJobData, string>,
    private readonly events: QueueEvents,
    private readonly onStatus: (s: QueueStatus) => void,
  ) {}

  static async create(o: QueueEvaluatorOptions): Promise<QueueEvaluator> {
    const name = o.queueName ?? DEFAULT_QUEUE;
    const connection = { url: o.url };
    const keep = o.keepCompleted ?? { ageSeconds: 24 * 3600, count: 10_000 };
    const queue = new Queue<QueueJobData, string>(name, {
      connection,
      defaultJobOptions: {
        // Retries of a processor that throws; a worker process that dies is covered by the workers' maxStalledCount.
        attempts: MAX_ATTEMPTS,
        removeOnComplete: { age: keep.ageSeconds, count: keep.count },
        removeOnFail: true,
      },
    });
    let events: QueueEvents | undefined;
    let ev: QueueEvaluator | undefined;
    // Errors are connection trouble (ioredis reconnects by itself): shown as status, never thrown.
    queue.on('error', (e) => ev?.setStatus({ error: e.message }));
    try {
      await withTimeout(queue.waitUntilReady(), o.connectTimeoutMs ?? 10_000, `cannot reach Redis at ${redactUrl(o.url)}`);
      // Read events from a minute ago (Redis's clock may differ from ours) rather than from '$', which is resolved
      // only at the first XREAD and could miss a job completing before it. Older events are ignored, and
      // whatever is missed the sweep finds.
      events = new QueueEvents(name, { connection, lastEventId: `${Date.now() - 60_000}-0` });
      const self = (ev = new QueueEvaluator(queue, events, o.onStatus ?? (() => {})));
      events.on('error', (e) => self.setStatus({ error: e.message }));
      events.on('completed', ({ jobId, returnvalue }) => self.completed(jobId, returnvalue));
      events.on('failed', ({ jobId, failedReason }) => self.failed(jobId, failedReason));
      await events.waitUntilReady();
      const { workers, threads } = await countWorkers(queue);
      self.setStatus({ workers, threads });
      self.timer = setInterval(() => (self.sweep(), self.remind()), o.pollMs ?? 2000);
      self.timer.unref();
      return self;
    } catch (e) {
      await Promise.allSettled([queue.close(), events?.close()]);
      throw e;
    }
  }

  /**
   * Jobs evaluated at once: the connected workers' threads (at least 1), each
   * evaluating DEFAULT_PER_WORLD creatures per world (./pool.ts); evolve.ts
   * sizes its screening batches by it.
   */
  get concurrency(): number {
    return Math.max(1, this.status.threads) * DEFAULT_PER_WORLD;
  }

  map(jobs: readonly EvalJob[], onResult: (o: EvalOutcome) => void | Promise<void>, signal?: AbortSignal): Promise<void> {
    if (this.closed) return Promise.reject(new Error('QueueEvaluator is closed'));
    if (!jobs.length || signal?.aborted) return Promise.resolve();
    const run: Run = {
      // The same job given twice has one id, hence one evaluation and one report.
      jobs: new Map(jobs.map((job) => [jobIdOf(job), job])),
      // a stopped run's waiting jobs are removed by the next sweep (or all let go at once while Redis is unreachable)
      batch: new Batch(onResult, signal, { stop: () => (this.status.error ? this.letGoOfStopped() : this.sweep()), settled: () => this.runs.delete(run) }),
    };
    this.runs.add(run);
    this.sweep(); // the first sweep enqueues the jobs (or finds them done)
    return run.batch.promise;
  }

  async close(): Promise<void> {
    if (this.closed) return;
    this.closed = true;
    clearInterval(this.timer);
    // Jobs left in the queue are still evaluated and kept: a resumed run finds them.
    for (const run of this.runs) {
      run.batch.abandon(new Error('QueueEvaluator closed'));
      run.jobs.clear();
      run.batch.finish();
    }
    // A graceful close waits for Redis to answer; while it is unreachable (or if it does not answer
    // soon) the connections are dropped instead, so that a paused coordinator can exit.
    // (BullMQ's own disconnect() waits for an 'end' that a reconnecting ioredis client never emits, and
    // the QUIT that close() sent stays queued for good: the clients are disconnected directly, which
    // stops their reconnecting, and nothing waits for that QUIT.)
    const graceful = Promise.allSettled([this.events.close(), this.queue.close()]);
    if (this.status.error === null && (await settlesWithin(graceful, CLOSE_WAIT_MS))) return;
    for (const client of await Promise.all([this.events.client, this.queue.client])) client.disconnect();
  }

  /** While Redis is unreachable, the status again with the same error, so that the printer can say how long it has been. */
  private remind(): void {
    if (this.status.error !== null && !this.closed) this.onStatus({ ...this.status });
  }

  /**
   * Redis is unreachable and a run was stopped: its outstanding jobs cannot be
   * looked at or removed, so map() lets go of them now rather than when Redis
   * returns. They stay in the queue, and a resumed run re-enqueues them under
   * the same ids and finds them (done, or still to do).
   */
  private letGoOfStopped(): void {
    for (const run of this.runs) {
      if (!run.batch.stopped) continue;
      for (const id of [...run.jobs.keys()]) this.drop(run, id);
    }
  }

  /** Runs a sweep now, or right after the one under way. */
  private sweep(): void {
    if (this.closed) return;
    if (this.sweeping) {
      this.sweepAgain = true;
      return;
    }
    this.sweeping = this.sweepOnce().finally(() => {
      this.sweeping = null;
      if (this.sweepAgain) {
        this.sweepAgain = false;
        this.sweep();
      }
    });
  }

  /**
   * Looks at every outstanding job: adds the ones the queue does not have (new,
   * or removed under us), reports finished ones whose event was missed, and
   * removes the waiting jobs of stopped runs.
   */
  private async sweepOnce(): Promise<void> {
    try {
      const missing = new Map<string, EvalJob>();
      const runs = [...this.runs]; // a run that starts meanwhile waits for the next sweep
      for (const run of runs) {
        await Promise.all([...run.jobs].map(([id, job]) => this.check(run, id, job, missing)));
      }
      if (missing.size) {
        await this.queue.addBulk(
          [...missing].map(([jobId, job]) => ({ name: 'evaluate', data: { key: job.key, job: toWire(job) }, opts: { jobId } })),
        );
      }
      const { workers, threads } = await countWorkers(this.queue);
      // Counted after the checks, so that jobs found already done do not show as waiting for workers.
      const pending = runs.reduce((n, run) => n + run.jobs.size, 0);
      this.setStatus({ workers, threads, pending, error: null });
    } catch (e) {
      this.setStatus({ error: (e as Error).message });
    }
  }

  private async check(run: Run, id: string, job: EvalJob, missing: Map<string, EvalJob>): Promise<void> {
    const state = await this.queue.getJobState(id);
    if (state === 'completed' || state === 'failed') {
      const j = await this.queue.getJob(id);
      if (j && state === 'completed') return this.completed(id, j.returnvalue);
      if (j) return this.failed(id, j.failedReason);
    }
    if (!run.batch.stopped) {
      if (state === 'unknown') missing.set(id, job);
      return;
    }
    if (state === 'active') {
      // Running ones are waited for, unless their worker is gone (lock expired): with no worker
      // left to notice the stall, the job would not move again and map() would never settle.
      if ((await (await this.queue.client).get(`${this.queue.toKey(id)}:lock`)) !== null) return;
    } else if (state !== 'unknown' && (await this.queue.remove(id)) !== 1) {
      return; // taken by a worker meanwhile: it is running now
    }
    this.drop(run, id);
  }

  private setStatus(change: Partial<QueueStatus>): void {
    const next = { ...this.status, ...change };
    if (next.error === null) next.errorSince = null;
    else if (this.status.error === null) next.errorSince = Date.now();
    const changed = (Object.keys(next) as (keyof QueueStatus)[]).some((k) => next[k] !== this.status[k]);
    this.status = next;
    if (changed && !this.closed) this.onStatus({ ...next });
    if (next.error !== null) this.letGoOfStopped();
  }

  private completed(id: string, returnvalue: unknown): void {
    for (const run of this.runs) {
      const job = run.jobs.get(id);
      if (!job) continue; // not ours, or already reported
      let outcome: EvalOutcome;
      try {
        const r = fromWire<QueueJobResult>(returnvalue as string);
        outcome = { key: job.key, result: r.result, attempts: r.attempts };
      } catch (e) {
        outcome = { key: job.key, result: failedResult(job.params, `unreadable result from the queue: ${String(e)}`), attempts: 1 };
      }
      this.report(run, id, outcome);
    }
  }

  /** BullMQ gave up on the job: its processor threw on every attempt, or it stalled (its worker died) too often. */
  private failed(id: string, reason: string): void {
    for (const run of this.runs) {
      const job = run.jobs.get(id);
      if (!job) continue;
      if (run.batch.stopped) this.drop(run, id); // like the local pool: after an abort a failed job is not reported
      else this.report(run, id, { key: job.key, result: failedResult(job.params, `queue: ${reason}`), attempts: MAX_ATTEMPTS });
    }
  }

  private report(run: Run, id: string, outcome: EvalOutcome): void {
    run.batch.deliver(outcome);
    this.drop(run, id);
  }

  private drop(run: Run, id: string): void {
    if (run.jobs.delete(id) && run.jobs.size === 0) run.batch.finish();
  }
}

/** While Redis stays unreachable, a line every this many seconds. */
export const OUTAGE_REMINDER_SECONDS = 10;

/**
 * A stderr line when the workers change, "waiting for workers" while there are
 * jobs and none to take them, and while Redis is unreachable a line at once and
 * then every OUTAGE_REMINDER_SECONDS, each saying what Ctrl-C does.
 */
export function queueStatusPrinter(
  queueName = DEFAULT_QUEUE,
  stream: NodeJS.WriteStream = process.stderr,
  now: () => number = Date.now,
): (s: QueueStatus) => void {
  let last = '';
  return (s) => {
    const outage = s.errorSince === null ? 0 : Math.floor((now() - s.errorSince) / 1000 / OUTAGE_REMINDER_SECONDS) * OUTAGE_REMINDER_SECONDS;
    const line = s.error
      ? `redis: ${outage > 0 ? `still unreachable after ${outage} s: ` : ''}${s.error}; retrying (Ctrl-C pauses the run, the queue keeps its jobs)`
      : s.workers === 0
        ? s.pending > 0
          ? `waiting for workers: none connected to queue "${queueName}" (start some with ./bin/upright worker --redis URL)`
          : ''
        : s.workers === null
          ? ''
          : `${s.workers} worker${s.workers === 1 ? '' : 's'} (${s.threads} thread${s.threads === 1 ? '' : 's'}) on queue "${queueName}"`;
    // On a terminal the progress bar is redrawn in place: clear it first.
    if (line && line !== last) stream.write(`${stream.isTTY ? '\r\x1b[K' : ''}upright: ${line}\n`);
    last = line;
  };
}

/** `./bin/upright worker --status`: who is connected and how many jobs are in each state. */
export async function queueStatus(url: string, queueName = DEFAULT_QUEUE) {
  const queue = new Queue(queueName, { connection: { url } });
  queue.on('error', () => {}); // the timeout below reports it
  try {
    await withTimeout(queue.client, 10_000, `cannot reach Redis at ${redactUrl(url)}`);
    const [counts, workers] = await Promise.all([
      queue.getJobCounts('waiting', 'active', 'delayed', 'prioritized', 'completed', 'failed'),
      countWorkers(queue),
    ]);
    return { queue: queueName, ...workers, counts };
  } finally {
    await queue.close();
  }
}
