/**
 * The evolution engine end to end: archives that depend only on seed and
 * parameters, whatever the worker count, and that survive SIGKILL.
 */
import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Archive } from '../server/archive.ts';
import { InlineEvaluator, failedResult, type Evaluator } from '../server/evaluator.ts';
import { evolve } from '../server/evolve.ts';
import { importGalleryFile } from '../server/gallery.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { presetParams } from '../shared/evolution.ts';
import type { Kernel } from '../shared/kernel.ts';
import { Rng } from '../shared/rng.ts';
import { snapshot } from './helpers/archive-snapshot.ts';

const BIN = join(__dirname, '../bin/upright');
const dir = mkdtempSync(join(tmpdir(), 'upright-evolve-'));
let kernel: Kernel;
beforeAll(async () => {
  kernel = await loadNodeKernel();
});
afterAll(() => {});


function cli(args: string[]) {
  return spawnSync(BIN, args, { encoding: 'utf8', timeout: 300_000 });
}

describe('evolution', () => {
  it('an in-process quick run fills every generation, with elites re-evaluated and parents recorded', async () => {
    const db = join(dir, 'inline.db');
    const archive = Archive.open(db);
    const params = presetParams('quick', { population: 8, elite: 2, generations: 2 });
    const run = archive.createRun({ preset: 'quick', seed: 3, params });
    const evaluator = new InlineEvaluator();
    const progress: string[] = [];
    const s = await evolve({ archive, evaluator, kernel, runId: run.id, onProgress: (p) => progress.push(p.phase) });
    expect(s.status).toBe('finished');
    expect(s.generations).toBe(3);
    for (let g = 0; g <= 2; g++) expect(archive.creaturesOf(run.id, g).map((c) => c.index)).toEqual([0, 1, 2, 3, 4, 5, 6, 7]);
    const g1 = archive.creaturesOf(run.id, 1);
    const g0 = archive.creaturesOf(run.id, 0);
    const best0 = [...g0].sort((a, b) => b.fitness - a.fitness || a.index - b.index);
    expect(g1[0].elite).toBe(true);
    expect(g1[0].parentA).toBe(best0[0].id);
    expect(g1[0].genome).toEqual(best0[0].genome);
    expect(g1[1].parentA).toBe(best0[1].id);
    // elites are re-scored under generation 1's longer evaluation
    if (g1[0].flags.length === 0) expect(g1[0].simSeconds).toBeCloseTo(2.5, 9);
    for (const c of g1.slice(2)) {
      expect(['crossover', 'picking', 'mutate-a', 'mutate-b', 'grafting', 'clone']).toContain(c.operator);
      expect(g0.map((x) => x.id)).toContain(c.parentA);
      expect(g0.map((x) => x.id)).toContain(c.parentB);
    }
    const stats = archive.generationStats(run.id);
    expect(stats.map((x) => x.generation)).toEqual([0, 1, 2]);
    expect(stats.every((x) => x.complete && x.evaluated === 8)).toBe(true);
    expect(stats[1].beta).toBeGreaterThan(stats[0].beta!); // SDS raises β
    expect(progress).toContain('generation-done');
    expect(archive.getRun(run.id)!.status).toBe('finished');
    archive.close();
  });

  it('screening accepts, in try order, the first N creatures scoring at least f_min, and counts the tries', async () => {
    const archive = Archive.open(join(dir, 'screen.db'));
    const params = presetParams('quick', { population: 4, elite: 1, generations: 1, minScore: 0.01 });
    const run = archive.createRun({ preset: 'quick', seed: 4, params });
    await evolve({ archive, evaluator: new InlineEvaluator(), kernel, runId: run.id });
    const g0 = archive.creaturesOf(run.id, 0);
    expect(g0).toHaveLength(4);
    expect(g0.every((c) => c.fitness >= 0.01 && c.flags.length === 0)).toBe(true);
    const tries = g0.map((c) => c.tries);
    expect([...tries].sort((a, b) => a - b)).toEqual(tries); // index order = try order
    const s = archive.generationStats(run.id)[0];
    expect(s.screeningTries).toBe(tries[3]); // stopped at the 4th acceptance
    expect(s.screeningTries!).toBeGreaterThan(4);
    archive.close();
  });

  it('a screening batch stops at the N-th acceptance: no try past it is evaluated, and the archive is the same as with small batches', async () => {
    const params = presetParams('quick', { population: 4, elite: 1, generations: 1, minScore: 0.01 });
    const screen = async (name: string, concurrency: number) => {
      const archive = Archive.open(join(dir, name));
      const run = archive.createRun({ preset: 'quick', seed: 4, params });
      const inline = new InlineEvaluator();
      const tried: string[] = [];
      // a batch is SCREENING_TRIES_PER_SLOT tries a slot: concurrency 1 gives 64, and 1/8 gives the minimum, 8
      const counting: Evaluator = {
        concurrency,
        close: () => inline.close(),
        map: (jobs, onResult, signal) => inline.map(jobs, (x) => (x.key.includes(':0:try') && tried.push(x.key), onResult(x)), signal),
      };
      await evolve({ archive, evaluator: counting, kernel, runId: run.id });
      const screeningTries = archive.generationStats(run.id)[0].screeningTries!;
      archive.close();
      return { tried, screeningTries, archive: snapshot(join(dir, name), run.id), runId: run.id };
    };
    const long = await screen('screen-long.db', 1);
    const short = await screen('screen-short.db', 1 / 8);
    expect(long.screeningTries).toBeLessThan(64); // one batch holds them all
    expect(long.screeningTries % 8).not.toBe(0); // so that a batch of 8 would have overrun
    expect(long.tried).toEqual(Array.from({ length: long.screeningTries }, (_, t) => `${long.runId}:0:try${t}`));
    expect(short.archive).toEqual(long.archive);
  });

  it('a creature whose evaluation keeps failing is archived flagged with score 0, and the run goes on', async () => {
    const archive = Archive.open(join(dir, 'failing.db'));
    const params = presetParams('quick', { population: 6, elite: 1, generations: 1 });
    const run = archive.createRun({ preset: 'quick', seed: 5, params });
    const inline = new InlineEvaluator();
    const flaky: Evaluator = {
      concurrency: 1,
      close: () => inline.close(),
      map: (jobs, onResult, signal) =>
        inline.map(
          jobs.filter((j) => !j.key.endsWith(':0:3')),
          onResult,
          signal,
        ).then(async () => {
          const bad = jobs.find((j) => j.key.endsWith(':0:3'));
          if (bad) await onResult({ key: bad.key, result: failedResult(bad.params, 'worker crashed twice'), attempts: 2 });
        }),
    };
    const s = await evolve({ archive, evaluator: flaky, kernel, runId: run.id });
    expect(s.status).toBe('finished');
    const c = archive.creatureAt(run.id, 0, 3)!;
    expect(c.fitness).toBe(0);
    expect(c.flags).toContain('evaluation-error');
    expect(c.notes).not.toContain('evaluated on attempt 2');
    expect(archive.creaturesOf(run.id, 1)).toHaveLength(6);
    archive.close();
  });

  it('a creature scored on a second attempt says so in its notes, a guard-flagged one too', async () => {
    const archive = Archive.open(join(dir, 'second-attempt.db'));
    const params = presetParams('quick', { population: 4, elite: 1, generations: 1 });
    const run = archive.createRun({ preset: 'quick', seed: 6, params });
    const inline = new InlineEvaluator();
    // Creatures 1 and 2 "were redelivered"; creature 2's result is also flagged by a guard, as 'fell' or
    // 'joint-failure' flag creatures that still score.
    const redelivered: Evaluator = {
      concurrency: 1,
      close: () => inline.close(),
      map: (jobs, onResult, signal) =>
        inline.map(jobs, (o) => {
          const i = Number(o.key.slice(o.key.lastIndexOf(':') + 1));
          if (i === 0) return onResult(o);
          return onResult({ ...o, attempts: 2, result: i === 2 ? { ...o.result, flags: ['joint-failure'] } : { ...o.result, flags: [] } });
        }, signal),
    };
    expect((await evolve({ archive, evaluator: redelivered, kernel, runId: run.id })).status).toBe('finished');
    expect(archive.creatureAt(run.id, 0, 0)!.notes).not.toContain('evaluated on attempt 2');
    expect(archive.creatureAt(run.id, 0, 1)!.notes).toContain('evaluated on attempt 2');
    expect(archive.creatureAt(run.id, 0, 2)!.flags).toEqual(['joint-failure']);
    expect(archive.creatureAt(run.id, 0, 2)!.notes).toContain('evaluated on attempt 2');
    archive.close();
  });

  it('one and two workers give identical archives, and a run killed with SIGKILL three times resumes to the same archive', async () => {
    const seed = 11;
    // quick bred to generation 7 (96 creatures): the last kill comes at 29–38 scored, which leaves more than
    // half the run still to do, so a fast machine cannot finish it between a poll and the kill.
    const generations = 7;
    const gens = ['--generations', String(generations)];
    const total = (generations + 1) * 12;
    const straight = join(dir, 'one-worker.db');
    const r1 = cli(['evolve', '--preset', 'quick', ...gens, '--seed', String(seed), '--workers', '1', '--db', straight]);
    expect(r1.status, r1.stderr).toBe(0);
    const summary = JSON.parse(r1.stdout);
    expect(summary).toMatchObject({ runId: 1, status: 'finished', generations: generations + 1 });
    expect(summary.best.fitness).toEqual(expect.any(Number));
    expect(r1.stderr).toMatch(/gen 0 done/);

    const killed = join(dir, 'killed.db');
    const rng = Rng.from(2026);
    // Kill at random points of the run's progress (not of the clock, which a fast machine outruns):
    // once the archive holds a random number of creatures in each of generations 0, 1 and 2.
    const targets = [rng.int(2, 12), rng.int(15, 26), rng.int(29, 38)];
    let started = false;
    let partial = 0;
    for (const target of targets) {
      const args = started ? ['resume', '1', '--workers', '2', '--db', killed] : ['evolve', '--preset', 'quick', ...gens, '--seed', String(seed), '--workers', '2', '--db', killed];
      started = true;
      const child = spawn(BIN, args, { stdio: ['ignore', 'pipe', 'pipe'] });
      const deadline = Date.now() + 120_000;
      while (countIn(killed) < target && Date.now() < deadline) await sleep(20);
      child.kill('SIGKILL');
      await new Promise((r) => child.on('exit', r));
      partial = countIn(killed);
      expect(partial).toBeGreaterThanOrEqual(target);
    }
    expect(partial).toBeLessThan(total); // killed mid-run every time
    const r2 = cli(['resume', '1', '--workers', '2', '--db', killed]);
    expect(r2.status, r2.stderr).toBe(0);

    const a = snapshot(straight, 1);
    const b = snapshot(killed, 1);
    expect(b.integrity).toBe('ok');
    expect(b.counts).toEqual(Array.from({ length: generations + 1 }, () => Array.from({ length: 12 }, (_, i) => i)));
    expect(b.creatures).toEqual(a.creatures);
    expect(b.stats).toEqual(a.stats);

    const runs = JSON.parse(cli(['runs', '--db', killed, '--json']).stdout);
    expect(runs[0]).toMatchObject({ id: 1, status: 'finished', preset: 'quick', generation: generations });
    const lines = cli(['export', '1', '--db', killed]).stdout.trim().split('\n').map((l) => JSON.parse(l));
    expect(lines).toHaveLength(total);
    for (const k of ['id', 'generation', 'index', 'genome', 'fitness', 'parents', 'operator']) expect(lines[20]).toHaveProperty(k);
    const csv = cli(['export', '1', '--format', 'alife', '--db', killed]).stdout.trim().split('\n');
    expect(csv[0]).toMatch(/^id,ancestor_list,origin_time/);
    expect(csv).toHaveLength(total + 1);
    expect(csv.filter((l) => l.includes('[NONE]'))).toHaveLength(12); // generation 0

    // the RESULTS figures come from the archive by one command
    const out = join(dir, 'report');
    const rep = cli(['report', '1', '--db', killed, '--out', out]);
    expect(rep.status, rep.stderr).toBe(0);
    const summary2 = JSON.parse(readFileSync(join(out, 'summary.json'), 'utf8'));
    expect(summary2.generations).toHaveLength(generations + 1);
    const check = Archive.open(killed);
    expect(summary2.generations.map((g: { mean: number }) => g.mean)).toEqual(check.generationStats(1).map((g) => g.mean));
    check.close();
    expect(summary2.contributionsToFittest.contributors).toBeGreaterThan(0);
    expect(readFileSync(join(out, 'scores.png')).subarray(1, 4).toString()).toBe('PNG');
    expect(readFileSync(join(out, 'contributions.png')).subarray(1, 4).toString()).toBe('PNG');
  }, 600_000);

  it('a finished run bred for more generations holds what a run created with them would, bit for bit', async () => {
    const params = presetParams('quick', { population: 8, elite: 2, generations: 2 });
    const fresh = join(dir, 'fresh-2.db');
    const extended = join(dir, 'extended-1-2.db');
    for (const [db, generations] of [[fresh, 2], [extended, 1]] as const) {
      const archive = Archive.open(db);
      const run = archive.createRun({ preset: 'quick', seed: 5, params: { ...params, generations } });
      expect((await evolve({ archive, evaluator: new InlineEvaluator(), kernel, runId: run.id })).status).toBe('finished');
      archive.close();
    }
    const before = snapshot(extended, 1);
    expect(before.counts).toHaveLength(2);
    expect(cli(['resume', '1', '--db', extended]).stderr).toMatch(/already finished \(--generations G breeds it further\)/);
    for (const [g, msg] of [['1', /more than run 1's 1, got 1/], ['x', /--generations must be an integer/], ['200000', /between 1 and 100000/]] as const) {
      const r = cli(['resume', '1', '--generations', g, '--db', extended]);
      expect(r.status, g).toBe(2);
      expect(r.stderr).toMatch(msg);
    }
    expect(snapshot(extended, 1)).toEqual(before); // a refused extension changes nothing
    // a halted run asked for the generations it already aims at just resumes (the same command twice works twice)
    const halted = join(dir, 'halted-1.db');
    const h = Archive.open(halted);
    h.createRun({ preset: 'quick', seed: 5, params: { ...params, generations: 1 } });
    h.close();
    const same = cli(['resume', '1', '--generations', '1', '--workers', '1', '--db', halted]);
    expect(same.status, same.stderr).toBe(0);
    expect(JSON.parse(same.stdout)).toMatchObject({ runId: 1, status: 'finished', generations: 2 });
    expect(snapshot(halted, 1)).toEqual(before);
    const r = cli(['resume', '1', '--generations', '2', '--workers', '1', '--db', extended]);
    expect(r.status, r.stderr).toBe(0);
    expect(JSON.parse(r.stdout)).toMatchObject({ runId: 1, status: 'finished', generations: 3 });
    const a = snapshot(fresh, 1);
    const b = snapshot(extended, 1);
    expect(b.creatures).toEqual(a.creatures);
    expect(b.stats).toEqual(a.stats);
    const check = Archive.open(extended);
    expect(check.getRun(1)!.params).toEqual(params);
    check.close();
  }, 300_000);

  it('refuses to breed a gallery run on: it holds an excerpt of each generation, and the run is left as it was', () => {
    const db = join(dir, 'gallery.db');
    const archive = Archive.open(db);
    const [id] = importGalleryFile(archive, join(__dirname, '../public/gallery.json.gz')).runs;
    const run = archive.getRun(id)!;
    archive.close();
    const before = snapshot(db, id);
    const r = cli(['resume', String(id), '--generations', String(run.params.generations + 1), '--workers', '1', '--db', db]);
    expect(r.status, r.stderr).toBe(2);
    expect(r.stderr).toMatch(new RegExp(`run ${id} holds only \\d+ of generation ${run.params.generations}'s ${run.params.population} creatures \\(an excerpt`));
    expect(snapshot(db, id)).toEqual(before);
    const after = Archive.open(db);
    expect(after.getRun(id)).toEqual(run); // status, parameters and gallery note unchanged
    after.close();
  });

  it('rejects bad command lines with a message', () => {
    const db = join(dir, 'bad.db');
    for (const [args, msg] of [
      [['evolve', '--preset', 'nope', '--db', db], /--preset must be one of/],
      [['evolve', '--preset', 'quick', '--population', '1', '--db', db], /--population/],
      [['evolve', '--preset', 'quick', '--elite', '50', '--db', db], /elite must be smaller/],
      [['resume', '99', '--db', db], /no run 99/],
      [['export', 'x', '--db', db], /RUN_ID/],
    ] as const) {
      const r = cli([...args]);
      expect(r.status, args.join(' ')).toBe(2);
      expect(r.stderr).toMatch(msg);
    }
  });
});

function countIn(db: string): number {
  try {
    const a = Archive.open(db);
    try {
      return a.listRuns().length ? a.countCreatures(1) : 0;
    } finally {
      a.close();
    }
  } catch {
    return 0;
  }
}
const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));
