/**
 * The RunManager (server/runs.ts) under requests that overlap: pause, resume,
 * stop and extend of one run arriving while the creatures in flight settle. The
 * evaluator here holds its batch until the test releases it, so the overlap
 * is by construction, not by timing.
 */
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Archive } from '../server/archive.ts';
import { type EvalJob, type EvalOutcome, type Evaluator, InlineEvaluator } from '../server/evaluator.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { DomainError } from '../server/errors.ts';
import { RunManager, type RunEvent } from '../server/runs.ts';
import type { Kernel } from '../shared/kernel.ts';
import { tempDir, waitFor } from './helpers/server.ts';

const tmp = tempDir('upright-runs-');
let kernel: Kernel;
beforeAll(async () => {
  kernel = await loadNodeKernel();
});
afterAll(() => tmp.remove());

/** An evaluator whose map() calls wait until release(); then it evaluates (or, aborted, drops) their jobs. */
function gated() {
  const inline = new InlineEvaluator();
  let open!: () => void;
  const gate = new Promise<void>((r) => (open = r));
  let calls = 0;
  const evaluator: Evaluator = {
    concurrency: 1,
    close: () => inline.close(),
    async map(jobs: readonly EvalJob[], onResult: (o: EvalOutcome) => void | Promise<void>, signal?: AbortSignal) {
      calls++;
      await gate;
      return inline.map(jobs, onResult, signal);
    },
  };
  return { evaluator, release: () => open(), calls: () => calls };
}

describe('RunManager', () => {
  it('a stop sent while a pause settles stays a stop, even with a resume sent between them', async () => {
    const archive = Archive.open(join(tmp.dir, 'overlap.db'));
    const g = gated();
    const runs = new RunManager(archive, g.evaluator, kernel);
    const events: RunEvent[] = [];
    runs.subscribe((e) => events.push(e));
    const run = runs.create({ preset: 'quick', population: 4, elite: 1, generations: 2, seed: 1 });
    await waitFor('the first batch in the evaluator', () => g.calls() === 1);

    const paused = runs.pause(run.id);
    const resumed = runs.resume(run.id).then(
      (r) => r,
      (e: unknown) => e,
    );
    const stopped = runs.stop(run.id);
    g.release();

    expect((await stopped).status).toBe('stopped');
    const r = await resumed;
    expect(r).toBeInstanceOf(DomainError);
    expect((r as DomainError).kind).toBe('conflict'); // 409 over HTTP
    expect((r as DomainError).message).toMatch(/stop/);
    await paused;
    expect(runs.isActive(run.id)).toBe(false);
    expect(archive.getRun(run.id)!.status).toBe('stopped');
    const statuses = events.filter((e) => e.runId === run.id && e.event === 'status').map((e) => (e.data as { status: string }).status);
    expect(statuses).toEqual(['running', 'stopped']);
    // and the run did not evolve any further: the evaluator saw only the first batch
    expect(g.calls()).toBe(1);
    await runs.close();
    archive.close();
  });

  it('a resume sent while a pause settles starts the run again once the pause has settled', async () => {
    const archive = Archive.open(join(tmp.dir, 'pause-resume.db'));
    const g = gated();
    const runs = new RunManager(archive, g.evaluator, kernel);
    const run = runs.create({ preset: 'quick', population: 4, elite: 1, generations: 1, seed: 2 });
    await waitFor('the first batch in the evaluator', () => g.calls() === 1);
    const paused = runs.pause(run.id);
    const resumed = runs.resume(run.id);
    g.release();
    await paused;
    expect((await resumed).status).toBe('running');
    await waitFor('the run to finish', () => archive.getRun(run.id)!.status === 'finished');
    await runs.close();
    archive.close();
  });

  it('an extend sent while a pause settles is refused, changing nothing; once paused, it breeds the run on', async () => {
    const archive = Archive.open(join(tmp.dir, 'pause-extend.db'));
    const g = gated();
    const runs = new RunManager(archive, g.evaluator, kernel);
    const run = runs.create({ preset: 'quick', population: 4, elite: 1, generations: 1, seed: 3 });
    await waitFor('the first batch in the evaluator', () => g.calls() === 1);
    const paused = runs.pause(run.id);
    const before = archive.getRun(run.id)!;
    let refused: unknown;
    try {
      runs.extend(run.id, 2);
    } catch (e) {
      refused = e;
    }
    expect(refused).toBeInstanceOf(DomainError);
    expect((refused as DomainError).kind).toBe('conflict'); // 409 over HTTP
    expect((refused as DomainError).message).toMatch(/pausing: wait until it has/);
    expect(archive.getRun(run.id)).toStrictEqual(before);
    g.release();
    expect((await paused).status).toBe('paused');
    expect(runs.extend(run.id, 2)).toMatchObject({ status: 'running', params: { generations: 2 } });
    await waitFor('the run to finish', () => archive.getRun(run.id)!.status === 'finished');
    expect(archive.generationStats(run.id).map((s) => [s.generation, s.complete])).toEqual([[0, true], [1, true], [2, true]]);
    await runs.close();
    archive.close();
  });
});
