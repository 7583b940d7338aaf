import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type EvalJob, type EvalOutcome, type Evaluator, InlineEvaluator } from '../server/evaluator.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { WorkerPool } from '../server/pool.ts';
import { evaluationParams } from '../shared/params.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { bits } from './helpers/engine.ts';

const params = evaluationParams({ fitness: { baseSeconds: 1.5 } });
const BAD_WORKER = new URL('./fixtures/bad-worker.ts', import.meta.url);
/** Hangs are cut short; everything else keeps the generous default. */
const HANG_TIMEOUT_MS = 1500;
const testTimeouts = (job: EvalJob) => (job.key.startsWith('hang:') ? HANG_TIMEOUT_MS : 30_000);

let jobs: EvalJob[];
/** InlineEvaluator's results by key, as bit patterns. */
const expected = new Map<string, unknown>();

async function collect(evaluator: Evaluator, batch: readonly EvalJob[], signal?: AbortSignal): Promise<Map<string, EvalOutcome>> {
  const out = new Map<string, EvalOutcome>();
  await evaluator.map(batch, (o) => void out.set(o.key, o), signal);
  return out;
}

/** Runs the first four good jobs with a bad one among them and checks the good ones came back untouched. */
async function withBadJob(pool: WorkerPool, bad: EvalJob): Promise<EvalOutcome> {
  const out = await collect(pool, [jobs[0], bad, jobs[1], jobs[2], jobs[3]]);
  expect(out.size).toBe(5);
  for (const j of jobs.slice(0, 4)) {
    expect(out.get(j.key)!.attempts).toBe(1);
    expect(bits(out.get(j.key)!.result)).toEqual(expected.get(j.key));
  }
  return out.get(bad.key)!;
}

function activeWorkerPorts(): number {
  return process.getActiveResourcesInfo().filter((r) => r === 'MessagePort').length;
}

beforeAll(async () => {
  const kernel = await loadNodeKernel();
  jobs = Array.from({ length: 6 }, (_, i) => ({ key: `test:0:${i}:0`, genome: randomGenome(Rng.from(9, i), kernel).genome, params }));
  const inline = new InlineEvaluator();
  await inline.map(jobs, (o) => void expected.set(o.key, bits(o.result)));
  await inline.close();
});

describe('WorkerPool', () => {
  it('gives results bit-identical to evaluating in this thread, several creatures per world', async () => {
    const pool = await WorkerPool.create({ workers: 2 });
    try {
      expect(pool.perWorld).toBeGreaterThan(1);
      expect(pool.concurrency).toBe(2 * pool.perWorld);
      const out = await collect(pool, jobs);
      // each thread shared one world among its three jobs; InlineEvaluator gave each a world of its own
      expect(pool.stats.maxShared).toBe(3);
      expect([...out.keys()].sort()).toEqual(jobs.map((j) => j.key).sort());
      for (const j of jobs) {
        expect(out.get(j.key)!.attempts).toBe(1);
        expect(bits(out.get(j.key)!.result)).toEqual(expected.get(j.key));
      }
      expect(jobs.some((j) => out.get(j.key)!.result.fitness !== 0)).toBe(true);
    } finally {
      await pool.close();
    }
  });

  describe('with misbehaving workers', () => {
    let pool: WorkerPool;
    let dir: string;
    beforeAll(async () => {
      pool = await WorkerPool.create({ workers: 2, workerUrl: BAD_WORKER, jobTimeoutMs: testTimeouts });
      dir = mkdtempSync(join(tmpdir(), 'upright-pool-'));
    });
    afterAll(async () => {
      await pool?.close();
      rmSync(dir, { recursive: true, force: true });
    });

    it.each([
      ['throws', 'crash', /worker crashed: crash on crash:/],
      ['calls process.exit', 'exit', /worker exited with code 3/],
      ['hangs', 'hang', new RegExp(`timed out after ${HANG_TIMEOUT_MS} ms`)],
    ])('a job whose worker %s twice comes back flagged, and the rest complete', async (_, kind, reason) => {
      const bad = await withBadJob(pool, { ...jobs[4], key: `${kind}:${jobs[4].key}` });
      expect(bad.attempts).toBe(2);
      expect(bad.result.flags).toEqual(['evaluation-error']);
      expect(bad.result.fitness).toBe(0);
      expect(bad.result.notes.join(' ')).toMatch(/attempt 1: .*; attempt 2: /);
      expect(bad.result.notes.join(' ')).toMatch(reason);
    });

    it('a job that fails once succeeds on its retry', async () => {
      const flaky = await withBadJob(pool, { ...jobs[4], key: `flaky:${join(dir, 'mark')}` });
      expect(flaky.attempts).toBe(2);
      expect(bits(flaky.result)).toEqual(expected.get(jobs[4].key));
    });

    it('still works after all that', async () => {
      const out = await collect(pool, jobs);
      for (const j of jobs) expect(bits(out.get(j.key)!.result)).toEqual(expected.get(j.key));
    });

    it('abort drops the rest, does not retry a running job that fails, and resolves', async () => {
      const ac = new AbortController();
      const seen: string[] = [];
      const batch = [{ ...jobs[0], key: 'hang:abort' }, ...jobs];
      await pool.map(batch, (o) => {
        seen.push(o.key);
        ac.abort(); // at the first result; besides the hang, only the job started on the freed worker runs on
      }, ac.signal);
      expect(seen.length).toBeGreaterThanOrEqual(1);
      expect(seen.length).toBeLessThanOrEqual(2);
      expect(seen).not.toContain('hang:abort'); // killed by its timeout, dropped without a retry
    });
  });

  it('abort: an already aborted signal starts nothing; the pool goes on afterwards', async () => {
    const pool = await WorkerPool.create({ workers: 2, perWorld: 1 });
    try {
      const seen: string[] = [];
      await pool.map(jobs, (o) => void seen.push(o.key), AbortSignal.abort());
      expect(seen).toEqual([]);

      const ac = new AbortController();
      await pool.map(jobs, (o) => void (seen.push(o.key), ac.abort()), ac.signal);
      expect(seen.length).toBeGreaterThanOrEqual(1);
      expect(seen.length).toBeLessThanOrEqual(3); // the first result, and the two jobs running when it came

      const out = await collect(pool, jobs.slice(0, 2));
      for (const j of jobs.slice(0, 2)) expect(bits(out.get(j.key)!.result)).toEqual(expected.get(j.key));
    } finally {
      await pool.close();
    }
  });

  it('abort with batched threads: the jobs no thread holds yet are dropped', async () => {
    const pool = await WorkerPool.create({ workers: 2 });
    try {
      const many = Array.from({ length: 3 * pool.capacity }, (_, i) => ({ ...jobs[i % jobs.length], key: `many:${i}` }));
      const ac = new AbortController();
      const seen: string[] = [];
      await pool.map(many, (o) => void (seen.push(o.key), ac.abort()), ac.signal);
      expect(seen.length).toBeGreaterThanOrEqual(1);
      // the first result, and what the threads held when the abort came (the first one's room was refilled before it)
      expect(seen.length).toBeLessThanOrEqual(pool.capacity + 1);
      expect(seen.length).toBeLessThan(many.length);
      const out = await collect(pool, jobs.slice(0, 2));
      for (const j of jobs.slice(0, 2)) expect(bits(out.get(j.key)!.result)).toEqual(expected.get(j.key));
    } finally {
      await pool.close();
    }
  });

  it('an error thrown by onResult rejects map, and onResult is not called again', async () => {
    const pool = await WorkerPool.create({ workers: 2 });
    try {
      let calls = 0;
      const done = pool.map(jobs, () => {
        calls++;
        throw new Error('caller bug');
      });
      await expect(done).rejects.toThrow('caller bug');
      expect(calls).toBe(1);
    } finally {
      await pool.close();
    }
  });

  it('create() rejects when the worker script cannot load', async () => {
    const before = activeWorkerPorts();
    await expect(WorkerPool.create({ workers: 1, workerUrl: new URL('./fixtures/no-such-worker.ts', import.meta.url) })).rejects.toThrow(/did not start/);
    expect(activeWorkerPorts()).toBe(before);
  });

  it('close() ends every worker and settles a map in progress', async () => {
    const before = activeWorkerPorts();
    const pool = await WorkerPool.create({ workers: 2, workerUrl: BAD_WORKER, jobTimeoutMs: testTimeouts });
    expect(activeWorkerPorts()).toBe(before + 2);
    const done = expect(pool.map([{ ...jobs[0], key: 'hang:close' }, ...jobs], () => {})).rejects.toThrow('WorkerPool closed');
    await pool.close();
    await done;
    expect(activeWorkerPorts()).toBe(before);
    await expect(pool.map(jobs, () => {})).rejects.toThrow('closed');
  });
});

describe('InlineEvaluator', () => {
  it('reports every job once with one attempt, and honours abort', async () => {
    const inline = new InlineEvaluator();
    const ac = new AbortController();
    const seen: string[] = [];
    await inline.map(jobs, (o) => void (seen.push(o.key), o.attempts === 1 && ac.abort()), ac.signal);
    expect(seen).toEqual([jobs[0].key]);
  });
});
