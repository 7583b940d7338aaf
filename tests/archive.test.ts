/**
 * The SQLite archive: round trips, idempotent inserts, queries, migrations,
 * crash safety under SIGKILL and the storage goal (docs/archive.md).
 */
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import Database from 'better-sqlite3';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Archive, type CreatureInput, SCHEMA_VERSION } from '../server/archive.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import type { Kernel } from '../shared/kernel.ts';
import { mean, sd } from '../shared/selection.ts';
import { sampleCreature, writerCreature, WRITER_PER_GENERATION } from './fixtures/archive-creatures.ts';
import { quadruped } from './helpers/genomes.ts';
import { presetParams } from '../shared/evolution.ts';

const QUICK = presetParams('quick');

const ROOT = join(__dirname, '..');
const WRITER = join(__dirname, 'fixtures/archive-writer.ts');
const dir = mkdtempSync(join(tmpdir(), 'upright-archive-'));
let kernel: Kernel;
let n = 0;
/** A fresh archive file for each test. */
const dbPath = () => join(dir, `a${++n}.db`);

beforeAll(async () => {
  kernel = await loadNodeKernel();
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

/** A cheap creature (hand-built genome) at (generation, index). */
function cheap(runId: number, generation: number, index: number, over: Partial<CreatureInput> = {}): CreatureInput {
  return { ...sampleCreature(kernel, runId, 0), genome: quadruped(), generation, index, ...over };
}

function withArchive<T>(fn: (a: Archive) => T, path = ':memory:'): T {
  const a = Archive.open(path);
  try {
    return fn(a);
  } finally {
    a.close();
  }
}

describe('archive', () => {
  it('round-trips every field of runs and creatures, to the bit', () => {
    const path = join(dir, 'nested/dirs/roundtrip.db'); // parent folders are created
    withArchive((a) => {
      const params = presetParams('quick', { population: 8, minScore: 0.1 + 0.2 });
      const run = a.createRun({ preset: 'quick', seed: 42, params });
      expect(run).toMatchObject({ preset: 'quick', seed: 42, params, status: 'running', generation: -1, note: null });
      expect(Date.parse(run.createdAt)).not.toBeNaN();
      const input0 = { ...sampleCreature(kernel, run.id, 7), generation: 0, index: 5 }; // flagged, with a note
      const id0 = a.insertCreature(input0);
      const input1: CreatureInput = { ...sampleCreature(kernel, run.id, 23), parentA: id0, parentB: id0, geneShareA: 0.1 + 0.2 };
      const id1 = a.insertCreature(input1);
      expect(a.getCreature(id0)).toStrictEqual({ id: id0, ...input0 });
      expect(a.getCreature(id1)).toStrictEqual({ id: id1, ...input1 });
      expect(a.creatureAt(run.id, 1, 3)).toStrictEqual({ id: id1, ...input1 });
      expect(a.getCreature(999)).toBeNull();
      expect(a.creatureAt(run.id, 0, 0)).toBeNull();
      expect(a.getRun(run.id)!.generation).toBe(1);
      expect(a.getRun(run.id)!.updatedAt >= run.updatedAt).toBe(true);
      expect(a.getRun(run.id + 1)).toBeNull();
    }, path);
    expect(existsSync(path)).toBe(true);
    const raw = new Database(path, { readonly: true });
    expect(raw.pragma('journal_mode', { simple: true })).toBe('wal');
    raw.close();
  });

  it('keeps run statuses and notes, and lists runs newest first', () => {
    withArchive((a) => {
      const r1 = a.createRun({ preset: 'a', seed: 1, params: QUICK });
      const r2 = a.createRun({ preset: 'b', seed: 2, params: QUICK });
      a.setRunStatus(r1.id, 'failed', 'worker crashed');
      a.setRunStatus(r1.id, 'paused'); // an omitted note is kept
      expect(a.getRun(r1.id)).toMatchObject({ status: 'paused', note: 'worker crashed' });
      a.setRunStatus(r1.id, 'finished', null);
      expect(a.getRun(r1.id)).toMatchObject({ status: 'finished', note: null });
      expect(a.listRuns().map((r) => r.id)).toEqual([r2.id, r1.id]);
      expect(() => a.setRunStatus(99, 'stopped')).toThrow(/no run 99/);
      expect(() => a.setRunStatus(r1.id, 'bogus' as never)).toThrow(/unknown run status/);
    });
  });

  it('hands out typed parameters, parsed once as they leave it, and names a run whose stored ones are corrupt', () => {
    const path = dbPath();
    let id = 0;
    withArchive((a) => {
      id = a.createRun({ preset: 'quick', seed: 1, params: QUICK }).id;
      expect(a.getRun(id)!.params).toStrictEqual(QUICK);
    }, path);
    const raw = new Database(path);
    raw.prepare('UPDATE runs SET params = ? WHERE id = ?').run(JSON.stringify({ ...QUICK, population: 1 }), id);
    raw.close();
    withArchive((a) => expect(() => a.getRun(id)).toThrow(new RegExp(`run ${id}'s parameters are corrupt: population`)), path);
  });

  it('inserts idempotently on (run, generation, index), and the key is unique in the schema', () => {
    const path = dbPath();
    withArchive((a) => {
      const run = a.createRun({ preset: 'p', seed: 1, params: QUICK });
      const id = a.insertCreature(cheap(run.id, 0, 0, { fitness: 1 }));
      expect(a.insertCreature(cheap(run.id, 0, 0, { fitness: 1 }))).toBe(id);
      expect(a.insertCreature(cheap(run.id, 0, 0, { fitness: 2, operator: 'other' }))).toBe(id); // changes nothing
      expect(a.countCreatures(run.id)).toBe(1);
      expect(a.getCreature(id)).toMatchObject({ fitness: 1, operator: 'random' });
      const other = a.createRun({ preset: 'p', seed: 2, params: QUICK });
      expect(a.insertCreature(cheap(other.id, 0, 0))).not.toBe(id); // the key includes the run
    }, path);
    const raw = new Database(path);
    // a copy of row 1 under a new id: the schema itself refuses the duplicate key
    raw.exec('CREATE TEMP TABLE copy AS SELECT * FROM creatures WHERE id = 1; UPDATE copy SET id = NULL');
    expect(() => raw.exec('INSERT INTO creatures SELECT * FROM copy')).toThrow(/UNIQUE constraint failed: creatures.run_id, creatures.generation, creatures.idx/);
    raw.close();
  });

  it('rejects creatures of unknown runs, bad parents and non-finite numbers, writing nothing', () => {
    withArchive((a) => {
      const run = a.createRun({ preset: 'p', seed: 1, params: QUICK });
      const other = a.createRun({ preset: 'p', seed: 2, params: QUICK });
      const p0 = a.insertCreature(cheap(run.id, 0, 0));
      const q0 = a.insertCreature(cheap(other.id, 0, 0));
      expect(() => a.insertCreature(cheap(99, 0, 0))).toThrow(/no run 99/);
      expect(() => a.insertCreature(cheap(run.id, 0, 1, { parentA: p0 }))).toThrow(/parent 1 is not an earlier creature/);
      expect(() => a.insertCreature(cheap(run.id, 1, 0, { parentB: q0 }))).toThrow(/parent 2 is not an earlier/);
      expect(() => a.insertCreature(cheap(run.id, 1, 0, { parentA: 12345 }))).toThrow(/parent 12345/);
      expect(() => a.insertCreature(cheap(run.id, 1, 0, { fitness: NaN }))).toThrow(/fitness must be a finite number/);
      expect(() => a.insertCreature(cheap(run.id, 1, 0, { gait: { ...cheap(0, 0, 0).gait, distance: Infinity } }))).toThrow(/gait.distance/);
      expect(() => a.insertCreature(cheap(run.id, 1, -1))).toThrow(/index must be an integer/);
      expect(() => a.insertCreature(cheap(run.id, 1, 0, { genome: { version: 2, genes: [] } as never }))).toThrow(/invalid genome/);
      expect(a.countCreatures(run.id)).toBe(1);
    });
  });

  it('orders creatures by index within a generation and by (generation, index) across the run', () => {
    withArchive((a) => {
      const run = a.createRun({ preset: 'p', seed: 1, params: QUICK });
      // inserted out of order, and across several iteration pages
      const keys: [number, number][] = [];
      for (let g = 2; g >= 0; g--) for (let i = 0; i < 200; i++) keys.push([g, (i * 73) % 200]);
      for (const [g, i] of keys) a.insertCreature(cheap(run.id, g, i, { fitness: (i * 37) % 11 }));
      expect(a.creaturesOf(run.id, 1).map((c) => c.index)).toEqual([...Array(200).keys()]);
      const all = [...a.iterateCreatures(run.id)];
      expect(all.map((c) => c.generation * 1000 + c.index)).toEqual(keys.map(([g, i]) => g * 1000 + i).sort((x, y) => x - y));
      expect(a.pedigree(run.id).map((p) => p.id)).toEqual(all.map((c) => c.id));
      expect(a.pedigree(run.id)[0]).toStrictEqual({
        id: all[0].id,
        generation: 0,
        index: 0,
        fitness: 0,
        parentA: null,
        parentB: null,
        operator: 'random',
        elite: false,
        geneShareA: null,
      });
      expect(a.countCreatures(run.id)).toBe(600);
      expect(a.countCreatures(run.id, 2)).toBe(200);
      expect(a.countCreatures(run.id, 3)).toBe(0);
      expect([...a.iterateCreatures(run.id + 1)]).toEqual([]);
    });
  });

  it('pages creatures with filters, sorting and stable ties', () => {
    withArchive((a) => {
      const run = a.createRun({ preset: 'p', seed: 1, params: QUICK });
      const fit = [0.5, 2, 1, 2, 0, 3];
      for (let g = 0; g < 2; g++) fit.forEach((f, i) => a.insertCreature(cheap(run.id, g, i, { fitness: f + g })));
      const at = (q: Parameters<Archive['queryCreatures']>[1]) => a.queryCreatures(run.id, q).map((c) => `${c.generation}:${c.index}`);
      expect(at({})).toEqual(['0:0', '0:1', '0:2', '0:3', '0:4', '0:5', '1:0', '1:1', '1:2', '1:3', '1:4', '1:5']);
      expect(at({ generation: 0, sort: 'fitness', order: 'desc' })).toEqual(['0:5', '0:1', '0:3', '0:2', '0:0', '0:4']);
      expect(at({ sort: 'fitness', order: 'desc', limit: 3 })).toEqual(['1:5', '0:5', '1:1']);
      expect(at({ sort: 'fitness', order: 'desc', limit: 3, offset: 3 })).toEqual(['1:3', '0:1', '0:3']);
      expect(at({ minFitness: 2, maxFitness: 3, sort: 'fitness' })).toEqual(['0:1', '0:3', '1:2', '0:5', '1:1', '1:3']);
      expect(at({ sort: 'index', order: 'desc', limit: 4 })).toEqual(['0:5', '1:5', '0:4', '1:4']);
      expect(at({ sort: 'generation', order: 'desc', limit: 2 })).toEqual(['1:0', '1:1']);
      expect(at({ generation: 5 })).toEqual([]);
      expect(a.queryCreatures(run.id, { limit: 1 })[0].genome).toEqual(quadruped());
      // the list pages' query: the same rows and fields, without the genome
      const q = { minFitness: 1, sort: 'fitness', order: 'desc', limit: 5, offset: 1 } as const;
      expect(a.queryCreatureSummaries(run.id, q)).toStrictEqual(a.queryCreatures(run.id, q).map(({ genome: _g, ...c }) => c));
      expect(() => a.queryCreatures(run.id, { sort: 'genome' as never })).toThrow(/unknown sort/);
      expect(() => a.queryCreatures(run.id, { order: 'up' as never })).toThrow(/unknown order/);
      expect(() => a.queryCreatures(run.id, { limit: -1 })).toThrow(/limit/);
    });
  });

  it('upserts generation statistics', () => {
    withArchive((a) => {
      const run = a.createRun({ preset: 'p', seed: 1, params: QUICK });
      const best = a.insertCreature(cheap(run.id, 0, 0));
      const base = {
        runId: run.id,
        evaluated: 3,
        mean: 0.1,
        sd: 0.2,
        best: 0.3,
        bestCreatureId: null,
        beta: null,
        screeningTries: null,
        screeningMean: null,
        screeningSd: null,
        complete: false,
      };
      a.putGenerationStats({ ...base, generation: 1 });
      a.putGenerationStats({ ...base, generation: 0 });
      const done = { ...base, generation: 0, evaluated: 8, bestCreatureId: best, beta: 1.5, screeningTries: 40, screeningMean: 0.01, screeningSd: 0.02, complete: true };
      a.putGenerationStats(done);
      const stats = a.generationStats(run.id);
      expect(stats.map((s) => s.generation)).toEqual([0, 1]);
      const { updatedAt, ...rest } = stats[0];
      expect(rest).toStrictEqual(done);
      expect(Date.parse(updatedAt)).not.toBeNaN();
      expect(stats[1].complete).toBe(false);
    });
  });

  it('keeps screening aggregates idempotently, grouped with creatures in one transaction', () => {
    withArchive((a) => {
      const run = a.createRun({ preset: 'p', seed: 1, params: QUICK });
      const scores = [0.3, 0.1, 0.7, 0, 0.25, 0.9];
      const flagged = [false, false, true, false, false, false];
      scores.forEach((f, t) => a.addScreeningTry(run.id, t, f, flagged[t]));
      a.addScreeningTry(run.id, 2, 5, false); // already counted: ignored
      expect(() => a.addScreeningTry(run.id, 7, 1, false)).toThrow(/try 7 recorded before try 6/);
      const kept = scores.filter((_, t) => !flagged[t]);
      const s = a.screeningStats(run.id);
      expect(s).toMatchObject({ tries: 6, flagged: 1 });
      expect(s.mean).toBeCloseTo(mean(kept), 12);
      expect(s.sd).toBeCloseTo(sd(kept), 12);
      expect(a.screeningCount(run.id)).toBe(6);
      expect(a.screeningStats(run.id + 1)).toEqual({ tries: 0, flagged: 0, mean: 0, sd: 0 });
      // a creature and its try land together, or neither does
      expect(() =>
        a.transaction(() => {
          a.insertCreature(cheap(run.id, 0, 0));
          a.addScreeningTry(run.id, 6, 1, false);
          throw new Error('crash between writes');
        }),
      ).toThrow(/crash between/);
      expect(a.countCreatures(run.id)).toBe(0);
      expect(a.screeningCount(run.id)).toBe(6);
      a.transaction(() => {
        a.insertCreature(cheap(run.id, 0, 0));
        a.addScreeningTry(run.id, 6, 1, false);
      });
      expect([a.countCreatures(run.id), a.screeningCount(run.id)]).toEqual([1, 7]);
    });
  });

  it('extendRun refuses population × generations over MAX_RUN_CREATURES and a count not above the run\'s, changing nothing', () => {
    withArchive((a) => {
      const params = presetParams('quick', { population: 1000 }); // generations 3
      const run = a.createRun({ preset: 'quick', seed: 1, params });
      for (const [g, message] of [
        [1001, /population × generations must not exceed 1,000,000 \(got 1000 × 1001\)/],
        [3, new RegExp(`more than run ${run.id}'s 3, got 3`)],
        [2, /more than/],
        [3.5, /more than/],
      ] as const) {
        expect(() => a.extendRun(run.id, g), String(g)).toThrow(RangeError);
        expect(() => a.extendRun(run.id, g), String(g)).toThrow(message);
        expect(a.getRun(run.id), String(g)).toStrictEqual(run);
      }
      // the cap itself is allowed, and only the count changes
      expect(a.extendRun(run.id, 1000).params).toStrictEqual({ ...params, generations: 1000 });
    });
  });

  it('deletes a run with its creatures, statistics and screening', () => {
    withArchive((a) => {
      const run = a.createRun({ preset: 'p', seed: 1, params: QUICK });
      const c0 = a.insertCreature(cheap(run.id, 0, 0));
      a.insertCreature(cheap(run.id, 1, 0, { parentA: c0 }));
      a.putGenerationStats({ runId: run.id, generation: 0, evaluated: 1, mean: 0, sd: 0, best: 0, bestCreatureId: c0, beta: null, screeningTries: null, screeningMean: null, screeningSd: null, complete: true });
      a.addScreeningTry(run.id, 0, 1, false);
      a.deleteRun(run.id);
      expect([a.getRun(run.id), a.countCreatures(run.id), a.generationStats(run.id), a.screeningCount(run.id)]).toEqual([null, 0, [], 0]);
      expect(a.integrityCheck()).toBe('ok');
    });
  });

  it('applies migrations once, re-opens fine, and refuses a newer schema', () => {
    const path = dbPath();
    withArchive((a) => a.createRun({ preset: 'p', seed: 1, params: QUICK }), path);
    const applied = () => {
      const raw = new Database(path, { readonly: true });
      const rows = raw.prepare('SELECT version, applied_at FROM schema_migrations ORDER BY version').all();
      raw.close();
      return rows;
    };
    const first = applied();
    expect(first.map((r) => (r as { version: number }).version)).toEqual([...Array(SCHEMA_VERSION).keys()].map((k) => k + 1));
    withArchive((a) => expect(a.listRuns()).toHaveLength(1), path);
    expect(applied()).toEqual(first);

    const raw = new Database(path);
    raw.prepare('INSERT INTO schema_migrations (version, applied_at) VALUES (?, ?)').run(SCHEMA_VERSION + 1, new Date().toISOString());
    raw.close();
    expect(() => Archive.open(path)).toThrow(new RegExp(`schema version ${SCHEMA_VERSION + 1}, newer than this program knows \\(${SCHEMA_VERSION}\\)`));
  });

  it('reports a corrupted row naming the creature', () => {
    const path = dbPath();
    const id = withArchive((a) => {
      const run = a.createRun({ preset: 'p', seed: 1, params: QUICK });
      a.insertCreature(cheap(run.id, 0, 0));
      return a.insertCreature(cheap(run.id, 0, 1));
    }, path);
    const raw = new Database(path);
    raw.prepare('UPDATE creatures SET genome = ? WHERE id = ?').run(Buffer.from('not deflate data'), id);
    raw.close();
    withArchive((a) => {
      expect(a.getCreature(id - 1)).not.toBeNull();
      expect(() => a.getCreature(id)).toThrow(new RegExp(`creature ${id} \\(run 1, generation 0, index 1\\) is corrupt`));
      expect(() => a.creaturesOf(1, 0)).toThrow(`creature ${id}`);
      expect(a.pedigree(1)).toHaveLength(2); // genealogy does not need genomes
      expect(a.queryCreatureSummaries(1).map((c) => c.id)).toEqual([id - 1, id]); // nor do list pages: the genome is not even read
    }, path);
  });

  it('survives SIGKILL mid-insert: integrity ok and exactly a prefix of the creatures, every reported one included', async () => {
    const path = dbPath();
    for (let round = 0; round < 3; round++) {
      const { runId, reported } = await killWriter(path, 200 + 150 * round);
      withArchive((a) => {
        expect(a.integrityCheck()).toBe('ok');
        const rows = [...a.iterateCreatures(runId)];
        const k = rows.length;
        expect(k).toBeGreaterThanOrEqual(reported);
        expect(rows.map((c) => c.generation * WRITER_PER_GENERATION + c.index)).toEqual([...Array(k).keys()]);
        const samples = Array.from({ length: 40 }, (_, i) => sampleCreature(kernel, runId, i));
        rows.forEach((c, i) => {
          // parents: the same index one generation back, as the writer sets them
          const parent = c.generation > 0 ? rows[i - WRITER_PER_GENERATION].id : null;
          expect(c).toStrictEqual({ ...writerCreature(samples, i), id: c.id, parentA: parent, parentB: parent });
        });
        expect(a.getRun(runId)!.generation).toBe(rows[k - 1].generation);
      }, path);
    }
  });

  it('stores at most 1 KB per creature on average (500 realistic creatures)', () => {
    const path = dbPath();
    withArchive((a) => {
      const run = a.createRun({ preset: 'quick', seed: 1, params: presetParams('quick', { population: 50 }) });
      const ids: number[] = [];
      for (let i = 0; i < 500; i++) {
        const c = sampleCreature(kernel, run.id, i, 50);
        const parents = c.generation > 0 ? [ids[i - 50], ids[i - 50 - c.index + ((c.index + 1) % 50)]] : [null, null];
        ids.push(a.insertCreature({ ...c, parentA: parents[0], parentB: parents[1] }));
      }
      const s = a.storageStats(run.id);
      console.log(`archive storage: ${s.bytesPerCreature.toFixed(1)} bytes per creature over ${s.creatures} creatures (dbstat: creatures table and its indexes)`);
      expect(s.creatures).toBe(500);
      expect(s.bytesPerCreature).toBeGreaterThan(100);
      expect(s.bytesPerCreature).toBeLessThanOrEqual(1024);
    }, path);
  });
});

/**
 * Runs tests/fixtures/archive-writer.ts on path, SIGKILLs it once it has
 * reported at least `after` inserts, and returns its run and the number of
 * inserts it had reported as returned.
 */
function killWriter(path: string, after: number): Promise<{ runId: number; reported: number }> {
  return new Promise((resolve, reject) => {
    const child = spawn(process.execPath, ['--import', 'tsx', WRITER, path], { cwd: ROOT, stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    let killed = false;
    child.stdout.setEncoding('utf8').on('data', (d: string) => {
      out += d;
      if (!killed && out.split('\n').length - 2 > after) {
        killed = true;
        child.kill('SIGKILL');
      }
    });
    child.stderr.setEncoding('utf8').on('data', (d: string) => (err += d));
    child.on('error', reject);
    child.on('exit', (code, signal) => {
      if (signal !== 'SIGKILL') return reject(new Error(`writer exited with ${code}: ${err}`));
      const lines = out.split('\n');
      const runId = Number(/^run (\d+)$/.exec(lines[0])![1]);
      // the last complete line is the last insert known to have returned
      const done = lines.slice(1, -1);
      resolve({ runId, reported: done.length });
    });
  });
}
