/**
 * Scale-out through BullMQ (server/queue.ts, server/queue-worker.ts) against a
 * real redis-server on 127.0.0.1: REDIS_URL if set (.ci/run starts a throwaway
 * one), else one started here. The archive must not depend on who evaluated
 * what, and BullMQ's at-least-once delivery must not show in it.
 */
import { type ChildProcess, spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { createServer, connect } from 'node:net';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { Queue } from 'bullmq';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Archive } from '../server/archive.ts';
import { DEFAULT_PER_WORLD, type EvalJob, type EvalOutcome, type Evaluator, InlineEvaluator } from '../server/evaluator.ts';
import { evolve } from '../server/evolve.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { OUTAGE_REMINDER_SECONDS, QueueEvaluator, type QueueStatus, jobIdOf, queueStatusPrinter, toWire } from '../server/queue.ts';
import { startQueueWorker, type QueueWorker } from '../server/queue-worker.ts';
import { evaluationParamsFor, presetParams, randomCandidate } from '../shared/evolution.ts';
import type { Kernel } from '../shared/kernel.ts';
import { snapshot } from './helpers/archive-snapshot.ts';

const BIN = join(__dirname, '../bin/upright');
const dir = mkdtempSync(join(tmpdir(), 'upright-queue-'));
// Fresh seeds each time, so that a long-lived REDIS_URL holding completed jobs of an earlier
// run (which would be reused, correctly) cannot spare the workers the work under test.
const SEED = 1000 + (Date.now() % 100_000);
let redisUrl = '';
let redis: ChildProcess | undefined;
let kernel: Kernel;
const children = new Set<ChildProcess>();
const closers: (() => Promise<unknown>)[] = [];

async function freePort(): Promise<number> {
  return new Promise((resolve, reject) => {
    const s = createServer().listen(0, '127.0.0.1', () => {
      const { port } = s.address() as { port: number };
      s.close(() => resolve(port));
    });
    s.on('error', reject);
  });
}

async function ping(port: number): Promise<boolean> {
  return new Promise((resolve) => {
    const c = connect(port, '127.0.0.1', () => c.write('PING\r\n'));
    c.on('data', (d) => {
      c.destroy();
      resolve(d.toString().startsWith('+PONG'));
    });
    c.on('error', () => resolve(false));
  });
}

async function waitFor(what: string, cond: () => boolean | Promise<boolean>, timeoutMs = 60_000): Promise<void> {
  const t0 = Date.now();
  while (!(await cond())) {
    if (Date.now() - t0 > timeoutMs) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 50));
  }
}

beforeAll(async () => {
  kernel = await loadNodeKernel();
  if (process.env.REDIS_URL) {
    redisUrl = process.env.REDIS_URL;
    return;
  }
  const port = await freePort();
  redis = spawn('redis-server', ['--bind', '127.0.0.1', '--port', String(port), '--save', '', '--appendonly', 'no', '--dir', dir], { stdio: 'ignore' });
  redisUrl = `redis://127.0.0.1:${port}`;
  await waitFor('redis-server', () => ping(port), 20_000);
});

afterAll(async () => {
  for (const close of closers) await close().catch(() => {});
  for (const c of children) if (c.exitCode === null && c.signalCode === null) c.kill('SIGKILL');
  redis?.kill('SIGTERM');
  rmSync(dir, { recursive: true, force: true });
});

/** A process of ours, with its output collected. */
function start(args: string[]) {
  const proc = spawn(BIN, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  children.add(proc);
  const out = { stdout: '', stderr: '' };
  proc.stdout!.on('data', (d) => (out.stdout += d));
  proc.stderr!.on('data', (d) => (out.stderr += d));
  const exited = new Promise<number | null>((resolve) => proc.on('exit', (code) => resolve(code)));
  return { proc, out, exited };
}

const quick = (seed: number, db: string, evaluation: string[]) =>
  start(['evolve', '--preset', 'quick', '--population', '6', '--generations', '1', '--seed', String(seed), '--db', db, ...evaluation]);
const worker = (lockMs: number) => start(['worker', '--redis', redisUrl, '--concurrency', '1', '--lock-ms', String(lockMs)]);


const SIX = Array.from({ length: 6 }, (_, i) => i);

describe('evolve --redis with worker processes', () => {
  it('two workers give the archive the local pool gives, creature by creature', async () => {
    const local = quick(SEED, join(dir, 'local.db'), ['--workers', '1']);
    // The coordinator first, to see it wait for workers and say so.
    const coordinator = quick(SEED, join(dir, 'queue.db'), ['--redis', redisUrl]);
    await waitFor('"waiting for workers"', () => /waiting for workers/.test(coordinator.out.stderr));
    const workers = [worker(5000), worker(5000)];
    expect(await coordinator.exited, coordinator.out.stderr).toBe(0);
    expect(await local.exited, local.out.stderr).toBe(0);
    expect(coordinator.out.stderr).toMatch(/upright: [12] workers? \([12] threads?\) on queue "upright"/);

    const a = snapshot(join(dir, 'local.db'), 1);
    const b = snapshot(join(dir, 'queue.db'), 1);
    expect(b.integrity).toBe('ok');
    expect(b.counts).toEqual([SIX, SIX]);
    expect(b.creatures).toEqual(a.creatures);
    expect(b.stats).toEqual(a.stats);

    // Graceful stop; between them they evaluated each creature once.
    for (const w of workers) w.proc.kill('SIGTERM');
    expect(await Promise.all(workers.map((w) => w.exited))).toEqual([0, 0]);
    const counts = workers.map((w) => Number(/stopped after (\d+) evaluation/.exec(w.out.stderr)?.[1]));
    expect(counts[0] + counts[1], workers.map((w) => w.out.stderr).join('\n')).toBe(12);
  }, 150_000);

  it('a worker SIGKILLed mid-job: another one takes the job, and no creature is missing or doubled', async () => {
    const lockMs = 1000; // a dead worker's job goes back to the queue within about 3 s
    const workers = [worker(lockMs), worker(lockMs)];
    const db = join(dir, 'killed.db');
    const coordinator = quick(SEED + 1, db, ['--redis', redisUrl]);
    const q = new Queue('upright', { connection: { url: redisUrl } });
    closers.push(() => q.close());
    const client = await q.client;
    // Kill a worker running a job, the job it started last. An evaluation is quick, so it may have
    // finished between the look and the SIGKILL: once the worker is dead its job says which
    // (finished by it, on its first start), and then a fresh worker takes its place and we look again.
    const live = () => workers.filter((w) => w.proc.exitCode === null && w.proc.signalCode === null);
    let victim: { job: string; pid: number } | undefined;
    while (!victim) {
      let shot: { job: string; w: (typeof workers)[number] } | undefined;
      await waitFor('a job on a worker', async () => {
        if (coordinator.proc.exitCode !== null) throw new Error(`the run ended before a worker was killed mid-job:\n${coordinator.out.stderr}`);
        let youngest = -1;
        for (const id of await client.lrange(q.keys.active, 0, -1)) {
          const [pb, processedOn] = await client.hmget(q.toKey(id), 'pb', 'processedOn');
          const pid = Number(/-(\d+)-\d+t$/.exec(pb ?? '')?.[1]);
          const w = live().find((x) => x.proc.pid === pid);
          if (w && Number(processedOn) > youngest) (youngest = Number(processedOn)), (shot = { job: id, w });
        }
        return shot !== undefined;
      });
      shot!.w.proc.kill('SIGKILL');
      await shot!.w.exited;
      const [finishedOn, ats] = await client.hmget(q.toKey(shot!.job), 'finishedOn', 'ats');
      if (finishedOn !== null && ats === '1') workers.push(worker(lockMs)); // too late: it had finished the job
      else victim = { job: shot!.job, pid: shot!.w.proc.pid! };
    }
    expect(await coordinator.exited, coordinator.out.stderr).toBe(0);
    const s = snapshot(db, 1);
    expect(s.integrity).toBe('ok');
    expect(s.counts).toEqual([SIX, SIX]);
    // The killed job was evaluated again elsewhere, and its creature says so.
    expect(await client.hget(q.toKey(victim.job), 'ats')).toBe('2');
    const [, g, i] = (JSON.parse((await client.hget(q.toKey(victim.job), 'data'))!) as { key: string }).key.split(':').map(Number);
    const archive = Archive.open(db);
    const creature = archive.creatureAt(1, g, i);
    archive.close();
    expect(creature?.notes, JSON.stringify(creature)).toContain('evaluated on attempt 2');
    for (const w of live()) {
      w.proc.kill('SIGTERM');
      expect(await w.exited).toBe(0);
    }
  }, 150_000);
});

describe('a Redis outage under a coordinator', () => {
  it('is said at once and again while it lasts, and Ctrl-C pauses the run and exits without Redis', async () => {
    // A Redis of its own, to kill.
    const port = await freePort();
    const own = spawn('redis-server', ['--bind', '127.0.0.1', '--port', String(port), '--save', '', '--appendonly', 'no', '--dir', dir], { stdio: 'ignore' });
    children.add(own);
    await waitFor('its redis-server', () => ping(port), 20_000);
    const db = join(dir, 'outage.db');
    const coordinator = quick(SEED + 2, db, ['--redis', `redis://127.0.0.1:${port}`]);
    await waitFor('"waiting for workers"', () => /waiting for workers/.test(coordinator.out.stderr));
    own.kill('SIGKILL');
    await waitFor('the outage said', () => /upright: redis: .*ECONNREFUSED.*; retrying \(Ctrl-C pauses the run/.test(coordinator.out.stderr));
    // and said again while it lasts (it once printed one line, then nothing)
    await waitFor('a reminder', () => /upright: redis: still unreachable after \d+ s: .*ECONNREFUSED/.test(coordinator.out.stderr));
    // Ctrl-C once: the run pauses (nothing can be asked of the queue) and the process exits
    coordinator.proc.kill('SIGINT');
    expect(await coordinator.exited, coordinator.out.stderr).toBe(0);
    expect(JSON.parse(coordinator.out.stdout)).toMatchObject({ runId: 1, status: 'paused' });
    const archive = Archive.open(db);
    expect(archive.getRun(1)!.status).toBe('paused');
    archive.close();
  }, 120_000);

  it('the printer repeats an unchanged error every OUTAGE_REMINDER_SECONDS, with how long it has lasted', () => {
    let t = 1_000_000;
    const lines: string[] = [];
    const print = queueStatusPrinter('q', { isTTY: false, write: (l: string) => lines.push(l) } as unknown as NodeJS.WriteStream, () => t);
    const down = { workers: 1, threads: 1, pending: 3, error: 'connect ECONNREFUSED', errorSince: t };
    print(down);
    t += 4_000;
    print(down); // nothing new yet
    t += (OUTAGE_REMINDER_SECONDS - 4) * 1000;
    print(down);
    t += OUTAGE_REMINDER_SECONDS * 1000;
    print(down);
    print({ ...down, error: null, errorSince: null });
    expect(lines).toEqual([
      'upright: redis: connect ECONNREFUSED; retrying (Ctrl-C pauses the run, the queue keeps its jobs)\n',
      `upright: redis: still unreachable after ${OUTAGE_REMINDER_SECONDS} s: connect ECONNREFUSED; retrying (Ctrl-C pauses the run, the queue keeps its jobs)\n`,
      `upright: redis: still unreachable after ${2 * OUTAGE_REMINDER_SECONDS} s: connect ECONNREFUSED; retrying (Ctrl-C pauses the run, the queue keeps its jobs)\n`,
      'upright: 1 worker (1 thread) on queue "q"\n',
    ]);
  });
});

describe('QueueEvaluator', () => {
  let n = 0;
  const queueName = () => `test-${process.pid}-${++n}`;
  const params = () => evaluationParamsFor(presetParams('quick'), 0);
  const jobs = (count: number, key = 'x'): EvalJob[] =>
    Array.from({ length: count }, (_, i) => ({ key: `${key}:0:${i}`, genome: randomCandidate(SEED, i, kernel), params: params() }));
  async function coordinator(name: string, onStatus?: (s: QueueStatus) => void) {
    const e = await QueueEvaluator.create({ url: redisUrl, queueName: name, pollMs: 100, onStatus });
    closers.push(() => e.close());
    return e;
  }
  async function inProcessWorker(name: string, executor: Evaluator, o: { lockMs?: number; concurrency?: number } = {}): Promise<QueueWorker> {
    const w = await startQueueWorker({ url: redisUrl, queueName: name, concurrency: o.concurrency ?? 1, lockMs: o.lockMs, executor });
    closers.push(() => w.close(true));
    return w;
  }

  it('reports a job delivered twice once, and the archive has one creature for it', async () => {
    const name = queueName();
    const w = await inProcessWorker(name, new InlineEvaluator());
    // Every completion is announced a second time, as a redelivered job would be.
    const q = new Queue(name, { connection: { url: redisUrl } });
    closers.push(() => q.close());
    const client = await q.client;
    w.worker.on('completed', (job, returnvalue) => {
      client.xadd(q.keys.events, '*', { event: 'completed', jobId: job.id!, returnvalue: JSON.stringify(returnvalue) }).catch(() => {});
    });
    let evaluations = 0;
    w.worker.on('completed', () => evaluations++);

    const inner = await coordinator(name);
    const calls = new Map<string, number>();
    const counting: Evaluator = {
      concurrency: 1,
      map: (js, onResult, signal) => inner.map(js, (o) => (calls.set(o.key, (calls.get(o.key) ?? 0) + 1), onResult(o)), signal),
      close: () => inner.close(),
    };
    const archive = Archive.open(join(dir, 'twice.db'));
    const run = archive.createRun({ preset: 'quick', seed: SEED, params: presetParams('quick', { population: 4, generations: 1 }) });
    const s = await evolve({ archive, evaluator: counting, kernel, runId: run.id });
    expect(s.status).toBe('finished');
    expect([...calls.values()]).toEqual(Array(8).fill(1));
    for (const g of [0, 1]) expect(archive.creaturesOf(run.id, g).map((c) => c.index)).toEqual([0, 1, 2, 3]);
    archive.close();
    // The worker counts a job after Redis has announced it: wait for its count to catch up.
    await waitFor('8 evaluations', () => evaluations === 8);

    // The same job twice in one call is one evaluation and one report.
    const [job] = jobs(1, 'dup');
    const got: EvalOutcome[] = [];
    await inner.map([job, job], (o) => void got.push(o));
    expect(got.map((o) => o.key)).toEqual(['dup:0:0']);
    await waitFor('9 evaluations', () => evaluations === 9);

    // A restarted coordinator re-enqueueing it finds the completed job: no worker needed, same result.
    await w.close();
    const again = await coordinator(name);
    const later: EvalOutcome[] = [];
    await again.map([job], (o) => void later.push(o));
    expect(later).toEqual(got);
    expect(evaluations).toBe(9);
  });

  it('says it waits for workers, counts their threads, and drops waiting jobs on abort', async () => {
    const name = queueName();
    const statuses: QueueStatus[] = [];
    const e = await coordinator(name, (s) => statuses.push(s));
    expect(e.concurrency).toBe(DEFAULT_PER_WORLD); // no workers yet, but evolve.ts sizes batches by it (jobs at once: a thread's per world)
    const controller = new AbortController();
    const got: EvalOutcome[] = [];
    const aborted = e.map(jobs(3), (o) => void got.push(o), controller.signal);
    await waitFor('waiting status', () => statuses.some((s) => s.workers === 0 && s.pending === 3));
    controller.abort();
    await aborted;
    expect(got).toEqual([]);
    const q = new Queue(name, { connection: { url: redisUrl } });
    closers.push(() => q.close());
    expect(await q.getJobCounts('waiting', 'active')).toMatchObject({ waiting: 0, active: 0 });

    // A worker joins: the next sweep counts its threads.
    const done = e.map(jobs(2), (o) => void got.push(o));
    await inProcessWorker(name, new InlineEvaluator(), { concurrency: 3 });
    await done;
    expect(got.map((o) => o.key).sort()).toEqual(['x:0:0', 'x:0:1']);
    // the same results as evaluating here, each evaluated once (the seed changes per run, and a
    // random creature may be flagged by a guard, so compare rather than expect no flags)
    const expected = new Map<string, EvalOutcome>();
    await new InlineEvaluator().map(jobs(2), (o) => void expected.set(o.key, o));
    for (const o of got) {
      expect(o.attempts, o.key).toBe(1);
      expect(o.result, o.key).toEqual(expected.get(o.key)!.result);
    }
    await waitFor('3 threads', () => e.concurrency === 3 * DEFAULT_PER_WORLD);
  });

  it('gives a job that keeps failing as a flagged result after 2 attempts', async () => {
    const name = queueName();
    const broken: Evaluator = { concurrency: 1, map: () => Promise.reject(new Error('no engine here')), close: async () => {} };
    await inProcessWorker(name, broken);
    const e = await coordinator(name);
    const got: EvalOutcome[] = [];
    await e.map(jobs(1), (o) => void got.push(o));
    expect(got).toHaveLength(1);
    expect(got[0].attempts).toBe(2);
    expect(got[0].result.flags).toEqual(['evaluation-error']);
    expect(got[0].result.notes.join()).toMatch(/no engine here/);
  });

  it('gives a job whose worker dies twice as a flagged result', async () => {
    const name = queueName();
    const lockMs = 500;
    // Workers that hang on every job and are then "killed" (closed without finishing): the job stalls.
    const hang: Evaluator = { concurrency: 1, map: () => new Promise(() => {}), close: async () => {} };
    const e = await coordinator(name);
    const got: EvalOutcome[] = [];
    const done = e.map(jobs(1), (o) => void got.push(o));
    const q = new Queue(name, { connection: { url: redisUrl } });
    closers.push(() => q.close());
    const [job] = jobs(1);
    for (let life = 1; life <= 2; life++) {
      const w = await inProcessWorker(name, hang, { lockMs });
      await waitFor(`start ${life}`, async () => (await q.getJob(jobIdOf(job)))?.attemptsStarted === life);
      await w.close(true);
    }
    await inProcessWorker(name, new InlineEvaluator(), { lockMs }); // notices the second stall, and fails the job
    await done;
    expect(got).toHaveLength(1);
    expect(got[0].attempts).toBe(2);
    expect(got[0].result.flags).toEqual(['evaluation-error']);
    expect(got[0].result.notes.join()).toMatch(/stalled/);
  });

  it('keeps -0 and non-finite numbers on the wire', async () => {
    const { fromWire } = await import('../server/queue.ts');
    const x = { a: -0, b: [NaN, Infinity, -Infinity, 1.5], c: { d: 0 } };
    const y = fromWire<typeof x>(toWire(x));
    expect(Object.is(y.a, -0)).toBe(true);
    expect(y.b).toEqual([NaN, Infinity, -Infinity, 1.5]);
    expect(Object.is(y.c.d, 0)).toBe(true);
  });
});
