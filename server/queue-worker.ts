/**
 * `./bin/upright worker --redis URL`: evaluates the jobs of the queue that a
 * coordinator fills (./queue.ts), on any machine with the project installed.
 *
 * The BullMQ processor hands each job to a local WorkerPool (./pool.ts), each
 * thread with its own Rapier and kernel, evaluating its jobs several creatures
 * per Rapier world; so the worker takes as many jobs at once as the pool
 * holds (WorkerPool.capacity), not one per thread. That
 * keeps evaluations off this process's event loop, so BullMQ keeps renewing
 * the job locks while they run, and it brings the pool's guarantees along: a
 * thread that crashes or hangs is replaced and its job retried once, then
 * returned as failedResult(). A whole process that dies (SIGKILL, power) stops
 * renewing its locks; another worker's stalled-job check then puts its jobs
 * back in the queue, once (maxStalledCount), after which they fail and the
 * coordinator records a flagged creature.
 */
import { Worker } from 'bullmq';
import { type EvalJob, type EvalOutcome, type Evaluator, MAX_ATTEMPTS } from './evaluator.ts';
import { WorkerPool } from './pool.ts';
import { DEFAULT_QUEUE, type QueueJobData, type QueueJobResult, fromWire, redactUrl, toWire, workerName } from './queue.ts';

/** BullMQ's default: a worker that stops renewing its locks (it died) is noticed within about twice this. */
export const DEFAULT_LOCK_MS = 30_000;

export interface QueueWorkerOptions {
  url: string;
  queueName?: string;
  /** Evaluation threads (each evaluating several jobs at once, see WorkerPool). */
  concurrency: number;
  /** The job lock's duration, also the stalled-job check's period (default DEFAULT_LOCK_MS); short in tests. */
  lockMs?: number;
  /** For tests: evaluates with this instead of a WorkerPool of `concurrency` threads; closed with the worker. */
  executor?: Evaluator;
}

export interface QueueWorker {
  worker: Worker<QueueJobData, string>;
  /** Stops taking jobs and waits for those in hand (force: does not wait; they stall and go to other workers), then closes the executor. */
  close(force?: boolean): Promise<void>;
}

export async function startQueueWorker(o: QueueWorkerOptions): Promise<QueueWorker> {
  const pool = o.executor ? null : await WorkerPool.create({ workers: o.concurrency });
  const executor = o.executor ?? pool!;
  // BullMQ jobs in hand at once: as many as the pool's threads hold (a test's executor: one per thread)
  const jobsAtOnce = pool ? pool.capacity : o.concurrency;
  const lockMs = o.lockMs ?? DEFAULT_LOCK_MS;
  const worker = new Worker<QueueJobData, string>(
    o.queueName ?? DEFAULT_QUEUE,
    async (job) => {
      const evalJob = fromWire<EvalJob>(job.data.job);
      let outcome: EvalOutcome | undefined;
      await executor.map([evalJob], (x) => {
        outcome = x;
      });
      if (!outcome) throw new Error('the evaluator returned no result');
      // Evaluations started for this job: earlier deliveries that died with their process, then this one's.
      const attempts = Math.max(0, job.attemptsStarted - 1) + outcome.attempts;
      return toWire({ result: outcome.result, attempts } satisfies QueueJobResult);
    },
    {
      connection: { url: o.url },
      concurrency: jobsAtOnce,
      name: workerName(o.concurrency),
      lockDuration: lockMs,
      stalledInterval: lockMs,
      maxStalledCount: MAX_ATTEMPTS - 1,
    },
  );
  // ioredis retries a lost connection by itself; say what is wrong once, not on every retry.
  let lastError = '';
  worker.on('error', (e) => {
    if (e.message !== lastError) process.stderr.write(`upright worker: redis: ${e.message}\n`);
    lastError = e.message;
  });
  try {
    await worker.waitUntilReady();
  } catch (e) {
    await Promise.allSettled([worker.close(true), executor.close()]);
    throw e;
  }
  return {
    worker,
    close: async (force = false) => {
      await worker.close(force);
      await executor.close();
    },
  };
}

/** The command: runs until SIGTERM or SIGINT, then finishes the jobs in hand; a second signal quits at once. */
export async function runQueueWorker(o: QueueWorkerOptions): Promise<void> {
  const log = (line: string) => process.stderr.write(`upright worker: ${line}\n`);
  const w = await startQueueWorker(o);
  let evaluated = 0;
  w.worker.on('completed', () => evaluated++);
  log(`${o.concurrency} thread${o.concurrency === 1 ? '' : 's'} on queue "${o.queueName ?? DEFAULT_QUEUE}" at ${redactUrl(o.url)} (pid ${process.pid}); SIGTERM or Ctrl-C stops`);
  await new Promise<void>((resolve) => {
    let stopping = false;
    const stop = () => {
      if (stopping) {
        log('quitting at once: the jobs in hand go to other workers once their locks expire');
        void w.close(true).finally(() => process.exit(130));
        return;
      }
      stopping = true;
      log('stopping: finishing the jobs in hand (signal again to quit at once)');
      void w.close().then(resolve);
    };
    process.on('SIGINT', stop);
    process.on('SIGTERM', stop);
  });
  log(`stopped after ${evaluated} evaluation${evaluated === 1 ? '' : 's'}`);
}
