/**
 * GET /api/creatures/:id/gait (server/gait-service.ts): the gait class from a
 * replay in the gait worker, the same as the trace's, cached by creature id;
 * a body that cannot be simulated has none; and the service's limits.
 */
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createServer, type UprightServer } from '../server/app.ts';
import { Archive } from '../server/archive.ts';
import { type EvalJob, type EvalOutcome, type Evaluator, InlineEvaluator } from '../server/evaluator.ts';
import { GaitBusyError, GaitService, measureGait } from '../server/gait-service.ts';
import { traceCreature } from '../server/trace.ts';
import { creatureGaitSchema } from '../shared/api.ts';
import type { Engine } from '../shared/engine.ts';
import { presetParams } from '../shared/evolution.ts';
import type { Genome } from '../shared/genome.ts';
import { evaluate } from '../shared/simulate.ts';
import { engine } from './helpers/engine.ts';
import { loadFixture } from './helpers/fixtures.ts';
import { gene, genome as makeGenome } from './helpers/genomes.ts';
import { call, tempDir } from './helpers/server.ts';

const tmp = tempDir('upright-gait-api-');
let server: UprightServer;
let e: Engine;
const ids: Record<string, number> = {};
const db = join(tmp.dir, 'gait.db');

beforeAll(async () => {
  e = await engine();
  const a = Archive.open(db);
  try {
    const runId = a.createRun({ preset: 'paper-b', seed: 1, params: presetParams('paper-b') }).id;
    // the stepper and the toppler were scored at paper-b's generation 10 (tests/trace.test.ts)
    const add = (name: string, index: number, genome: Genome, fitness?: (f: number) => number) => {
      const params = loadFixture('stepper').params;
      const r = evaluate(e, genome, params);
      ids[name] = a.insertCreature({
        runId, generation: 10, index, genome, fitness: fitness ? fitness(r.fitness) : r.fitness, area: r.area, damage: r.damage, steps: r.steps, simSeconds: r.simSeconds,
        limbs: r.limbs, gait: r.gait, flags: r.flags, notes: r.notes, parentA: null, parentB: null, operator: 'random', elite: false, geneShareA: null, tries: 1,
      });
    };
    add('stepper', 0, loadFixture('stepper').genome);
    add('toppler', 1, loadFixture('toppler').genome);
    add('tampered', 2, loadFixture('stepper').genome, (f) => f + 1);
    add('invalid', 3, makeGenome(gene('LIMB', -1), gene('HEAD', 0)));
  } finally {
    a.close();
  }
  server = await createServer({ db, port: 0, evaluator: new InlineEvaluator(), clientDir: join(tmp.dir, 'no-client'), resume: false });
});

afterAll(async () => {
  await server?.close();
  tmp.remove();
});

describe('GET /api/creatures/:id/gait', () => {
  it("gives the trace's class and figures, replayed in the gait worker, and says the replay matches the archive", async () => {
    const { genome, params } = loadFixture('stepper');
    const expected = traceCreature(e, genome, params, 1).summary.gait;
    const r = await call(server.url, 'GET', `/api/creatures/${ids.stepper}/gait`);
    expect(r.status).toBe(200);
    expect(r.headers.get('cache-control')).toBe('no-store');
    const body = creatureGaitSchema.parse(r.body);
    expect(body).toEqual({ creature: ids.stepper, gait: expected, verified: true });
    expect(body.gait!.class).toBe('crawler');
  });

  it('computes each creature once: concurrent and later requests get the same answer', async () => {
    // A server of its own whose gait jobs are counted (run in this thread, as ./gait-worker.ts runs them).
    let jobs = 0;
    const counting: Evaluator = {
      concurrency: 1,
      async map(js, onResult) {
        for (const job of js) {
          jobs++;
          await onResult({ key: job.key, result: measureGait(e, job.genome, job.params), attempts: 1 });
        }
      },
      async close() {},
    };
    const own = await createServer({ db, port: 0, evaluator: new InlineEvaluator(), clientDir: join(tmp.dir, 'no-client'), resume: false, gait: { evaluator: counting } });
    try {
      const url = `/api/creatures/${ids.toppler}/gait`;
      const [a, b] = await Promise.all([call(own.url, 'GET', url), call(own.url, 'GET', url)]);
      expect(a.body).toEqual(b.body);
      expect(a.body.gait.class).toBe('toppler');
      expect((await call(own.url, 'GET', url)).body).toEqual(a.body);
      expect(jobs).toBe(1);
      expect((await call(own.url, 'GET', `/api/creatures/${ids.stepper}/gait`)).body.gait.class).toBe('crawler');
      expect(jobs).toBe(2);
    } finally {
      await own.close();
    }
  });

  it('a replay that differs from the archived score is not verified; a body that fails the quality checks has no class', async () => {
    expect((await call(server.url, 'GET', `/api/creatures/${ids.tampered}/gait`)).body).toMatchObject({ verified: false, gait: { class: 'crawler' } });
    const bad = await call(server.url, 'GET', `/api/creatures/${ids.invalid}/gait`);
    expect(bad.status).toBe(200);
    expect(creatureGaitSchema.parse(bad.body)).toMatchObject({ gait: null, verified: null, note: expect.stringMatching(/quality checks: gene 0 must be a TORSO/) });
  });

  it('an unknown creature is a 404, a query parameter a 400, a POST a 405', async () => {
    expect((await call(server.url, 'GET', '/api/creatures/999999/gait')).status).toBe(404);
    expect((await call(server.url, 'GET', `/api/creatures/${ids.stepper}/gait?x=1`)).status).toBe(400);
    expect((await call(server.url, 'POST', `/api/creatures/${ids.stepper}/gait`, { json: {} })).status).toBe(405);
  });

  it('with too many classes being computed the answer is 503 with Retry-After, the message from the service', async () => {
    // maxPending 0: every class not cached yet is one too many
    const busy = await createServer({ db, port: 0, evaluator: new InlineEvaluator(), clientDir: join(tmp.dir, 'no-client'), resume: false, gait: { maxPending: 0 } });
    try {
      const r = await call(busy.url, 'GET', `/api/creatures/${ids.stepper}/gait`);
      expect(r.status).toBe(503);
      expect(r.headers.get('retry-after')).toBe('2');
      expect(r.body).toEqual({ error: '0 gait classes are being computed; try again shortly' });
    } finally {
      await busy.close();
    }
  });
});

describe('GaitService', () => {
  /** Runs measureGait in this thread when released, counting the jobs it was given. */
  class HeldEvaluator implements Evaluator {
    readonly concurrency = 1;
    jobs = 0;
    fail = false;
    private release!: () => void;
    private held = new Promise<void>((r) => (this.release = r));
    async map(jobs: readonly EvalJob[], onResult: (o: EvalOutcome) => void | Promise<void>): Promise<void> {
      for (const job of jobs) {
        this.jobs++;
        await this.held;
        const result = this.fail ? evaluate(e, job.genome, job.params) : measureGait(e, job.genome, job.params);
        await onResult({ key: job.key, result, attempts: 1 });
      }
    }
    go() {
      this.release();
    }
    async close() {}
  }
  const { genome, params, fx } = loadFixture('toppler');
  const creature = (id: number) => ({ id, genome, fitness: fx.archivedFitness as number });

  it('caches by creature id, shares a computation in flight, and refuses more than maxPending at once', async () => {
    const ev = new HeldEvaluator();
    const s = new GaitService({ evaluator: ev, maxPending: 2 });
    const a = s.gaitOf(creature(1), params);
    const a2 = s.gaitOf(creature(1), params);
    const b = s.gaitOf(creature(2), params);
    expect(() => s.gaitOf(creature(3), params)).toThrow(GaitBusyError);
    ev.go();
    const [ra, ra2, rb] = await Promise.all([a, a2, b]);
    expect(ra).toBe(ra2);
    expect(ra).toMatchObject({ creature: 1, verified: true, gait: { class: 'toppler' } });
    expect(rb.creature).toBe(2);
    expect(ev.jobs).toBe(2);
    await s.gaitOf(creature(1), params);
    await s.gaitOf(creature(3), params);
    expect(ev.jobs).toBe(3);
    await s.close();
  });

  it('a failed replay (no gait figures in the answer) is reported and not cached', async () => {
    const ev = new HeldEvaluator();
    ev.fail = true;
    ev.go();
    const s = new GaitService({ evaluator: ev });
    expect(await s.gaitOf(creature(1), params)).toMatchObject({ gait: null, verified: null, note: expect.stringMatching(/^the replay failed/) });
    ev.fail = false;
    expect((await s.gaitOf(creature(1), params)).gait?.class).toBe('toppler');
    expect(ev.jobs).toBe(2);
    await s.close();
  });
});
