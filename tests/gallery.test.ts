/**
 * The gallery (shared/gallery.ts, server/gallery.ts): built from a tiny real
 * evolution, it holds the right featured creatures and their whole ancestry,
 * survives JSON, imports field for field (parents remapped) into a fresh
 * archive, only on the archive's first start, replays to the bit, and is
 * served by the real server; malformed files are refused naming the field.
 */
import { spawn, spawnSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import Database from 'better-sqlite3';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createServer } from '../server/app.ts';
import { Archive, type CreatureRecord } from '../server/archive.ts';
import { InlineEvaluator } from '../server/evaluator.ts';
import { evolve } from '../server/evolve.ts';
import {
  buildGallery,
  buildGalleryRun,
  encodeGalleryFile,
  galleryMetaKey,
  galleryOf,
  importGallery,
  importGalleryOnFirstStart,
  readGallery,
} from '../server/gallery.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { creatureSchema, runListSchema } from '../shared/api.ts';
import { evaluationParamsFor, evolutionParamsSchema, presetParams } from '../shared/evolution.ts';
import { Pedigree } from '../shared/genealogy.ts';
import { type Gallery, GalleryError, galleryNoteOf, parseGallery, refKey } from '../shared/gallery.ts';
import { evaluate } from '../shared/simulate.ts';
import { compareScores } from '../client/viewer/verify.ts';
import { bits, engine } from './helpers/engine.ts';
import { call } from './helpers/server.ts';

const BIN = join(__dirname, '../bin/upright');
mkdirSync(join(__dirname, 'tmp'), { recursive: true });
const dir = mkdtempSync(join(__dirname, 'tmp', 'gallery-'));
const SRC = join(dir, 'source.db');
const TOP = 3;
let plainRun: number;
let screenedRun: number;
let gallery: Gallery;
let galleryFile: string;
let n = 0;
/** A fresh archive path in the temp folder. */
const fresh = (name: string) => join(dir, `${name}-${++n}.db`);

beforeAll(async () => {
  const kernel = await loadNodeKernel();
  const archive = Archive.open(SRC);
  try {
    const evaluator = new InlineEvaluator();
    plainRun = archive.createRun({ preset: 'quick', seed: 3, params: presetParams('quick', { population: 6, elite: 1, generations: 2 }) }).id;
    await evolve({ archive, evaluator, kernel, runId: plainRun });
    screenedRun = archive.createRun({ preset: 'quick', seed: 4, params: presetParams('quick', { population: 4, elite: 1, generations: 1, minScore: 0.01 }) }).id;
    await evolve({ archive, evaluator, kernel, runId: screenedRun });
    gallery = buildGallery(archive, [{ runId: plainRun, title: 'Plain: a tiny run', description: 'For the tests.' }, screenedRun], { top: TOP });
  } finally {
    archive.close();
  }
  galleryFile = join(dir, 'gallery.json');
  writeFileSync(galleryFile, JSON.stringify(gallery));
}, 120_000);

afterAll(() => rmSync(dir, { recursive: true, force: true }));

/** Every creature of the run, by id. */
function creaturesOf(db: string, runId: number): Map<number, CreatureRecord> {
  const a = Archive.open(db);
  try {
    return new Map([...a.iterateCreatures(runId)].map((c) => [c.id, c]));
  } finally {
    a.close();
  }
}

/** A creature's fields that do not depend on the archive's ids, parents as (generation:index), numbers as bits. */
function portable(c: CreatureRecord, all: Map<number, CreatureRecord>) {
  const at = (id: number | null) => (id === null ? null : refKey(all.get(id)!));
  const { id: _id, runId: _run, parentA, parentB, ...rest } = c;
  return bits({ ...rest, parentA: at(parentA), parentB: at(parentB) });
}

describe('building a gallery', () => {
  it('features the best of each generation and the top K of the last, with every ancestor and nothing else', () => {
    const all = creaturesOf(SRC, plainRun);
    const a = Archive.open(SRC);
    const stats = a.generationStats(plainRun);
    a.close();
    const run = gallery.runs[0];
    expect(run.title).toBe('Plain: a tiny run');
    expect(run.description).toBe('For the tests.');
    expect(gallery.runs[1].title).toBe('quick, seed 4'); // the default title

    // featured, computed here from the archive rather than by the builder's route
    const last = Math.max(...stats.map((s) => s.generation));
    expect(last).toBe(2);
    const expected = new Map<string, string>();
    for (const s of stats) {
      const c = all.get(s.bestCreatureId!)!;
      expect(c.fitness).toBe(s.best);
      expected.set(refKey(c), `best of generation ${s.generation}`);
    }
    const ranked = [...all.values()].filter((c) => c.generation === last).sort((x, y) => y.fitness - x.fitness || x.index - y.index);
    expect(refKey(ranked[0])).toBe(refKey(all.get(stats[last].bestCreatureId!)!));
    // the next best whose score is not featured yet in that generation, labelled by rank
    const seen = [ranked[0].fitness];
    ranked.forEach((c, rank) => {
      if (seen.length === TOP || seen.includes(c.fitness)) return;
      seen.push(c.fitness);
      expected.set(refKey(c), `${['1st', '2nd', '3rd', '4th', '5th', '6th'][rank]} of generation ${last}`);
    });
    expect(seen).toHaveLength(TOP);
    const featured = new Map(run.creatures.filter((c) => c.featured !== null).map((c) => [refKey(c), c.featured]));
    expect(featured).toEqual(expected);

    // the closure: every parent is included, and every included creature is featured or an ancestor of one
    const byRef = new Map([...all.values()].map((c) => [refKey(c), c]));
    const ancestry = new Set<string>();
    const walk = (c: CreatureRecord) => {
      if (ancestry.has(refKey(c))) return;
      ancestry.add(refKey(c));
      for (const p of [c.parentA, c.parentB]) if (p !== null) walk(all.get(p)!);
    };
    for (const key of expected.keys()) walk(byRef.get(key)!);
    const included = new Set(run.creatures.map(refKey));
    expect(included).toEqual(ancestry);
    for (const c of run.creatures) for (const p of [c.parentA, c.parentB]) if (p) expect(included.has(refKey(p))).toBe(true);
    // a real excerpt of the run, reaching back to generation 0
    expect(included.size).toBeLessThan(all.size);
    expect(run.source.creatures).toBe(all.size);
    expect(run.creatures.some((c) => c.generation === 0 && c.featured === null)).toBe(true);

    // statistics of every generation, the best by its place
    expect(run.generations.map((g) => g.generation)).toEqual([0, 1, 2]);
    run.generations.forEach((g, i) => expect(g.bestCreature).toEqual({ generation: i, index: all.get(stats[i].bestCreatureId!)!.index }));
    expect(run.screening).toBeNull();
    expect(gallery.runs[1].screening!.tries).toBeGreaterThan(4);
  });

  it('round-trips through JSON to the same value, bit for bit', () => {
    const back = parseGallery(JSON.parse(JSON.stringify(gallery)));
    expect(bits(back)).toEqual(bits(gallery));
    expect(readGallery(galleryFile).gallery).toEqual(gallery);
  });

  it('keeps only complete generations of a run still evolving, and refuses a run without one', () => {
    const db = fresh('unfinished');
    const a = Archive.open(db);
    try {
      const src = Archive.open(SRC);
      const run = src.getRun(plainRun)!;
      const g2 = src.creaturesOf(plainRun, 2);
      const earlier = [...src.iterateCreatures(plainRun)].filter((c) => c.generation < 2);
      const stats = src.generationStats(plainRun);
      src.close();
      const id = a.createRun({ preset: run.preset, seed: run.seed, params: run.params }).id;
      expect(() => buildGalleryRun(a, { runId: id })).toThrow(/no complete generation/);
      const ids = new Map<number, number>();
      for (const c of [...earlier, ...g2.slice(0, 3)]) {
        ids.set(c.id, a.insertCreature({ ...c, runId: id, parentA: c.parentA && ids.get(c.parentA)!, parentB: c.parentB && ids.get(c.parentB)! }));
      }
      for (const s of stats.slice(0, 2)) a.putGenerationStats({ ...s, runId: id, bestCreatureId: ids.get(s.bestCreatureId!)! });
      const g = buildGalleryRun(a, { runId: id });
      expect(g.generations.map((s) => s.generation)).toEqual([0, 1]);
      expect(Math.max(...g.creatures.map((c) => c.generation))).toBe(1);
      expect(g.source.status).toBe('running');
      expect(() => buildGalleryRun(a, { runId: 999 })).toThrow(/no run 999/);
    } finally {
      a.close();
    }
  });
});

describe('importing a gallery', () => {
  it('copies every field of every creature, the statistics and the screening, with parents remapped', () => {
    const db = fresh('import');
    const a = Archive.open(db);
    // a run already there, so the new ids differ from the source's
    a.createRun({ preset: 'quick', seed: 1, params: presetParams('quick') });
    const ids = importGallery(a, gallery);
    const src = Archive.open(SRC);
    try {
      expect(ids).toHaveLength(2);
      // the dashboard lists the newest first: the file's first run comes first
      expect(a.listRuns().map((r) => r.id).slice(0, 2)).toEqual(ids);
      for (const [k, sourceId] of [plainRun, screenedRun].entries()) {
        const g = gallery.runs[k];
        const from = src.getRun(sourceId)!;
        const to = a.getRun(ids[k])!;
        expect(to.status).toBe('finished');
        expect(galleryNoteOf(to.note)).toEqual({ title: g.title, description: g.description });
        expect(to.note).toContain('not the whole run');
        expect(galleryNoteOf(from.note)).toBeNull();
        expect(JSON.stringify(to.params)).toBe(JSON.stringify(from.params));
        expect([to.preset, to.seed, to.createdAt]).toEqual([from.preset, from.seed, from.createdAt]);

        const fromAll = creaturesOf(SRC, sourceId);
        const toAll = new Map([...a.iterateCreatures(ids[k])].map((c) => [c.id, c]));
        expect(toAll.size).toBe(g.creatures.length);
        const fromByRef = new Map([...fromAll.values()].map((c) => [refKey(c), c]));
        for (const c of toAll.values()) {
          expect(portable(c, toAll)).toEqual(portable(fromByRef.get(refKey(c))!, fromAll));
          if (c.parentA !== null) expect(c.parentA).not.toBe(fromByRef.get(refKey(c))!.parentA); // really renumbered
        }
        const at = (all: Map<number, CreatureRecord>, id: number | null) => (id === null ? null : refKey(all.get(id)!));
        const stats = (db: Archive, run: number, all: Map<number, CreatureRecord>) =>
          db.generationStats(run).map(({ runId: _r, updatedAt: _u, bestCreatureId, ...s }) => bits({ ...s, best: at(all, bestCreatureId) }));
        expect(stats(a, ids[k], toAll)).toEqual(stats(src, sourceId, fromAll));
        expect(bits(a.screeningAggregate(ids[k]))).toEqual(bits(src.screeningAggregate(sourceId)));
        expect(a.screeningStats(ids[k])).toEqual(src.screeningStats(sourceId));
      }
      expect(a.screeningAggregate(ids[1])).not.toBeNull();
    } finally {
      src.close();
      a.close();
    }
  });

  it('gives featured creatures the genealogy they have in the whole run', () => {
    const db = fresh('genealogy');
    const a = Archive.open(db);
    const [id] = importGallery(a, gallery);
    const src = Archive.open(SRC);
    try {
      const fromRows = src.pedigree(plainRun);
      const toRows = a.pedigree(id);
      const whole = new Pedigree(fromRows);
      const excerpt = new Pedigree(toRows);
      const key = (rows: typeof fromRows) => new Map(rows.map((r) => [r.id, `${r.generation}:${r.index}`]));
      const fromKey = key(fromRows);
      const toKey = key(toRows);
      const byRef = new Map(fromRows.map((r) => [`${r.generation}:${r.index}`, r.id]));
      const mix = (p: Pedigree, keys: Map<number, string>, c: number, k: number) =>
        [...p.contributions(c, k).entries()].map(([x, share]) => [keys.get(x), share]).sort();
      for (const c of gallery.runs[0].creatures.filter((x) => x.featured !== null && x.generation > 0)) {
        const to = toRows.find((r) => r.generation === c.generation && r.index === c.index)!.id;
        const from = byRef.get(refKey(c))!;
        for (let k = 0; k < c.generation; k++) expect(mix(excerpt, toKey, to, k)).toEqual(mix(whole, fromKey, from, k));
      }
      const best = (db: Archive, run: number) => new Map(db.generationStats(run).map((s) => [s.generation, s.bestCreatureId!]));
      const mixes = (p: Pedigree, keys: Map<number, string>, b: Map<number, number>) =>
        p.convergence(b, 'pedigree').points.map((pt) => ({ g: pt.generation, best: keys.get(pt.id), mix: pt.mix.map((m) => [keys.get(m.id), m.share]) }));
      expect(mixes(excerpt, toKey, best(a, id))).toEqual(mixes(whole, fromKey, best(src, plainRun)));
    } finally {
      src.close();
      a.close();
    }
  });

  it('replays featured creatures to the stored bits with the run’s parameters', async () => {
    const db = fresh('replay');
    const a = Archive.open(db);
    try {
      const [id] = importGallery(a, gallery);
      const params = evolutionParamsSchema.parse(a.getRun(id)!.params);
      const e = await engine(params.sim.rapierBuild);
      const featured = gallery.runs[0].creatures.filter((c) => c.featured !== null);
      expect(featured.length).toBeGreaterThanOrEqual(TOP + 1);
      for (const f of featured) {
        const c = a.creatureAt(id, f.generation, f.index)!;
        const r = evaluate(e, c.genome, evaluationParamsFor(params, c.generation));
        expect(bits({ fitness: r.fitness, area: r.area, damage: r.damage, steps: r.steps, gait: r.gait })).toEqual(
          bits({ fitness: c.fitness, area: c.area, damage: c.damage, steps: c.steps, gait: c.gait }),
        );
      }
    } finally {
      a.close();
    }
  });

  it('adds the meta table to an archive of schema version 1, keeping its runs', () => {
    const db = fresh('v1');
    const a = Archive.open(db);
    a.createRun({ preset: 'quick', seed: 1, params: presetParams('quick') });
    a.close();
    // back to what a version-1 program left
    const raw = new Database(db);
    raw.exec(`DROP TABLE meta; DELETE FROM schema_migrations WHERE version = 2`);
    raw.close();
    const b = Archive.open(db);
    try {
      expect(b.listRuns()).toHaveLength(1);
      expect(b.getMeta('x')).toBeNull();
      b.setMeta('x', '1');
      b.setMeta('x', '2');
      b.setMeta('x_y', '3');
      expect(b.getMeta('x')).toBe('2');
      expect(b.listMeta('x_').map((m) => m.key)).toEqual(['x_y']); // _ is not a wildcard
    } finally {
      b.close();
    }
  });
});

describe('first start', () => {
  const count = (db: string) => {
    const a = Archive.open(db);
    try {
      return a.listRuns().length;
    } finally {
      a.close();
    }
  };
  const start = (db: string, file = galleryFile) => {
    const a = Archive.open(db);
    try {
      return importGalleryOnFirstStart(a, file);
    } finally {
      a.close();
    }
  };

  it('imports into a new archive once: not again on the next start, and a deleted gallery run stays deleted', () => {
    const db = fresh('first');
    const first = start(db);
    expect(first.action).toBe('imported');
    expect(first.runs).toHaveLength(2);
    expect(count(db)).toBe(2);
    expect(start(db).action).toBe('already');
    expect(count(db)).toBe(2);
    const a = Archive.open(db);
    a.deleteRun(first.runs[0]);
    const record = JSON.parse(a.getMeta(galleryMetaKey(readGallery(galleryFile).sha256))!);
    expect(record).toMatchObject({ status: 'imported', version: 1, runs: first.runs });
    a.close();
    expect(start(db).action).toBe('already');
    expect(count(db)).toBe(1);
    // the same content written differently is the same gallery
    const reformatted = join(dir, 'reformatted.json');
    writeFileSync(reformatted, JSON.stringify(gallery, null, 2).replace(/\n/g, '\r\n'));
    expect(start(db, reformatted).action).toBe('already');
    // and so is the same content gzipped (the shipped file is public/gallery.json.gz)
    const packed = join(dir, 'packed.json.gz');
    writeFileSync(packed, encodeGalleryFile(packed, JSON.stringify(gallery)));
    expect(readFileSync(packed).subarray(0, 2)).toEqual(Buffer.from([0x1f, 0x8b]));
    expect(readGallery(packed).gallery).toEqual(gallery);
    expect(start(db, packed).action).toBe('already');
    writeFileSync(packed, Buffer.from(JSON.stringify(gallery))); // not gzip under a .gz name
    expect(() => readGallery(packed)).toThrow(/is not valid gzipped JSON/);
    // a different gallery file is imported once too
    const other = join(dir, 'other.json');
    writeFileSync(other, JSON.stringify({ ...gallery, runs: [{ ...gallery.runs[1], title: 'Another' }] }));
    expect(start(db, other)).toMatchObject({ action: 'imported' });
    expect(start(db, other).action).toBe('already');
    expect(count(db)).toBe(2);
  });

  it('leaves an archive that already has runs of its own alone, for good', () => {
    const db = fresh('own');
    const a = Archive.open(db);
    const own = a.createRun({ preset: 'quick', seed: 1, params: presetParams('quick') });
    a.close();
    const r = start(db);
    expect(r.action).toBe('skipped');
    expect(r.message).toMatch(/already had 1 run of its own.*gallery --import/);
    expect(count(db)).toBe(1);
    const b = Archive.open(db);
    b.deleteRun(own.id);
    b.close();
    expect(start(db).action).toBe('already'); // decided once
    expect(count(db)).toBe(0);
  });

  it('a missing file is not an error, and records nothing', () => {
    const db = fresh('missing');
    expect(start(db, join(dir, 'nope.json'))).toMatchObject({ action: 'missing', message: expect.stringMatching(/no gallery file at .*nope\.json/) });
    expect(start(db).action).toBe('imported');
  });
});

describe('malformed gallery files', () => {
  const broken = (mutate: (g: any) => void) => {
    const g = JSON.parse(JSON.stringify(gallery));
    mutate(g);
    return g;
  };
  const cases: [string, (g: any) => void, RegExp][] = [
    ['a wrong type', (g) => { g.runs[0].creatures[0].fitness = 'high'; }, /^invalid gallery: runs\.0\.creatures\.0\.fitness: expected number/],
    ['a missing field', (g) => { delete g.runs[0].creatures[1].genome; }, /runs\.0\.creatures\.1\.genome: expected object/],
    ['an unknown version', (g) => { g.version = 2; }, /^invalid gallery: version: expected 1/],
    ['an unknown field', (g) => { g.runs[0].colour = 'red'; }, /runs\.0: Unrecognized key: "colour"/],
    ['a bad genome', (g) => { g.runs[0].creatures[0].genome.genes = []; }, /runs\.0\.creatures\.0\.genome\.genes: Too small/],
    ['parameters this version cannot replay', (g) => { g.runs[0].params.population = -1; }, /runs\.0\.params\.population: Too small/],
    [
      'a parent left out',
      (g) => { g.runs[0].creatures = g.runs[0].creatures.filter((c: any) => !(c.generation === 0 && c.featured === null)); },
      /runs\.0\.creatures\.\d+\.parent[AB]: parent \(generation 0, index \d+\) is not in the excerpt/,
    ],
    [
      'a best creature left out',
      (g) => { g.runs[0].generations[0].bestCreature = { generation: 0, index: 99 }; },
      /runs\.0\.generations\.0\.bestCreature: best creature \(generation 0, index 99\) is not in the excerpt/,
    ],
    ['no runs', (g) => { g.runs = []; }, /runs: Too small/],
  ];

  it.each(cases)('refuses %s, naming the field', (_what, mutate, message) => {
    const data = broken(mutate);
    expect(() => parseGallery(data)).toThrow(GalleryError);
    expect(() => parseGallery(data)).toThrow(message);
  });

  it('is reported on start with its reason, importing and recording nothing', () => {
    const db = fresh('malformed');
    const file = join(dir, 'malformed.json');
    writeFileSync(file, JSON.stringify(broken(cases[0][1])));
    const a = Archive.open(db);
    try {
      const r = importGalleryOnFirstStart(a, file);
      expect(r.action).toBe('invalid');
      expect(r.message).toMatch(/malformed\.json is not imported: invalid gallery: runs\.0\.creatures\.0\.fitness/);
      writeFileSync(file, '{"version": 1,');
      expect(importGalleryOnFirstStart(a, file).message).toMatch(/is not valid JSON/);
      expect(a.listRuns()).toHaveLength(0);
      expect(a.listMeta('gallery:')).toHaveLength(0);
    } finally {
      a.close();
    }
  });

  it('a run that fails to insert leaves no trace of itself, and a failed first-start import leaves none of the gallery', () => {
    // the archive refusing the first run of the file (imported last), after its creatures went in
    const failing = (db: string) => {
      const a = Archive.open(db);
      const setRunStatus = a.setRunStatus.bind(a);
      a.setRunStatus = (id, status, note) => {
        if (note?.includes('Plain')) throw new Error('disk full');
        setRunStatus(id, status, note);
      };
      return a;
    };
    const a = failing(fresh('rollback'));
    try {
      expect(() => importGallery(a, gallery)).toThrow(/^gallery run 0 \("Plain: a tiny run"\): disk full$/);
      // the other run, in its own transaction, is whole; the failed one left no creature behind
      expect(a.listRuns().map((r) => galleryNoteOf(r.note)?.title)).toEqual(['quick, seed 4']);
      expect(a.storageStats().creatures).toBe(gallery.runs[1].creatures.length);
    } finally {
      a.close();
    }
    const b = failing(fresh('rollback-start'));
    try {
      const r = importGalleryOnFirstStart(b, galleryFile);
      expect(r).toMatchObject({ action: 'invalid', message: expect.stringMatching(/could not be imported: gallery run 0 .*disk full/) });
      expect(b.listRuns()).toHaveLength(0);
      expect(b.listMeta('gallery:')).toHaveLength(0); // so the next start tries again
    } finally {
      b.close();
    }
  });
});

describe('the server with a gallery', () => {
  const clientDir = join(dir, 'client');
  beforeAll(() => {
    mkdirSync(clientDir, { recursive: true });
    writeFileSync(join(clientDir, 'index.html'), '<!doctype html><title>stub dashboard</title>');
    writeFileSync(join(clientDir, 'viewer.html'), '<!doctype html><html><head><title>stub viewer</title></head></html>');
  });
  const serve = (db: string, gallery: string | null) => {
    const lines: string[] = [];
    return createServer({ db, port: 0, evaluator: new InlineEvaluator(), clientDir, gallery, log: (l) => lines.push(l) }).then((s) => ({ s, lines }));
  };

  it('lists the gallery runs and serves their featured creatures, replayable, at /c/RUN/ID; a restart imports nothing', async () => {
    const db = fresh('server');
    let { s, lines } = await serve(db, galleryFile);
    try {
      expect(lines).toEqual([expect.stringMatching(/^upright: imported the gallery .*gallery\.json: runs \d+, \d+$/)]);
      const runs = runListSchema.parse((await call(s.url, 'GET', '/api/runs')).body);
      expect(runs.map((r) => galleryNoteOf(r.note)?.title)).toEqual(['Plain: a tiny run', 'quick, seed 4']);
      expect(runs.every((r) => r.status === 'finished' && !r.active)).toBe(true);
      const run = runs[0];
      const stats = (await call(s.url, 'GET', `/api/runs/${run.id}/generations`)).body as { generation: number; bestCreatureId: number }[];
      expect(stats.map((x) => x.generation)).toEqual([0, 1, 2]);
      const e = await engine(evolutionParamsSchema.parse(run.params).sim.rapierBuild);
      for (const { bestCreatureId: id } of stats) {
        const page = await call(s.url, 'GET', `/c/${run.id}/${id}`);
        expect(page.status).toBe(200);
        expect(page.text).toContain('stub viewer');
        // what the viewer does: replay with the creature's evaluation parameters, compare with the stored score
        const c = creatureSchema.parse((await call(s.url, 'GET', `/api/creatures/${id}`)).body);
        expect(c.runId).toBe(run.id);
        expect(compareScores(c, evaluate(e, c.genome, c.evaluation)).verdict).toBe('verified');
        if (c.generation > 0) {
          const contributions = await call(s.url, 'GET', `/api/creatures/${id}/contributions?generation=0`);
          expect(contributions.status).toBe(200);
          expect(contributions.body.ancestors.reduce((t: number, x: { contribution: number }) => t + x.contribution, 0)).toBeCloseTo(1, 12);
          expect((await call(s.url, 'GET', `/api/creatures/${id}/pedigree?depth=50`)).status).toBe(200);
        }
      }
      expect((await call(s.url, 'GET', `/api/runs/${run.id}/convergence`)).body.points).toHaveLength(2);
      expect((await call(s.url, 'POST', `/api/runs/${run.id}/resume`, { json: {} })).status).toBe(409);
      await s.close();

      ({ s, lines } = await serve(db, galleryFile));
      expect(lines).toEqual([]); // already imported: nothing to say
      expect((await call(s.url, 'GET', '/api/runs')).body).toHaveLength(2);
    } finally {
      await s.close();
    }
  });

  it('starts without a gallery file, or with a malformed one, saying why in one line', async () => {
    const missing = await serve(fresh('server-missing'), join(dir, 'absent.json'));
    try {
      expect(missing.s.gallery?.action).toBe('missing');
      expect(missing.lines).toEqual([expect.stringMatching(/^upright: no gallery file at .*absent\.json$/)]);
      expect((await call(missing.s.url, 'GET', '/api/runs')).body).toEqual([]);
    } finally {
      await missing.s.close();
    }
    const file = join(dir, 'bad-server.json');
    writeFileSync(file, JSON.stringify({ ...gallery, version: 7 }));
    const bad = await serve(fresh('server-bad'), file);
    try {
      expect(bad.lines).toEqual([expect.stringMatching(/^upright: the gallery file .*bad-server\.json is not imported: invalid gallery: version: expected 1/)]);
      expect((await call(bad.s.url, 'GET', '/api/runs')).body).toEqual([]);
    } finally {
      await bad.s.close();
    }
    const none = await serve(fresh('server-none'), null);
    try {
      expect(none.s.gallery).toBeNull();
      expect(none.lines).toEqual([]);
    } finally {
      await none.s.close();
    }
  });
});

describe('./bin/upright gallery', () => {
  const cli = (args: string[]) => {
    const r = spawnSync(BIN, ['gallery', ...args], { encoding: 'utf8', timeout: 60_000 });
    return { code: r.status, out: r.stdout, err: r.stderr };
  };
  /** The same, without blocking: the error cases start together. */
  const cliAsync = (args: string[]) =>
    new Promise<{ code: number | null; err: string }>((resolve, reject) => {
      const p = spawn(BIN, ['gallery', ...args], { stdio: ['ignore', 'ignore', 'pipe'], timeout: 60_000 });
      let err = '';
      p.stderr.setEncoding('utf8').on('data', (d: string) => (err += d));
      p.on('error', reject);
      p.on('close', (code) => resolve({ code, err }));
    });

  it('writes the file and says what it wrote; --import adds it to an archive', () => {
    const out = join(dir, 'cli', 'gallery.json');
    const r = cli(['--from', `${SRC}:${plainRun}:Plain: tiny`, '--from', `${SRC}:${screenedRun}`, '--description', 'one', '--description', 'two', '--top', String(TOP), '--out', out]);
    expect(r.err).toBe('');
    expect(r.code).toBe(0);
    const summary = JSON.parse(r.out);
    const written = readFileSync(out, 'utf8');
    expect(summary).toMatchObject({ bytes: Buffer.byteLength(written), creatures: gallery.runs[0].creatures.length + gallery.runs[1].creatures.length });
    expect(summary.runs.map((x: { title: string }) => x.title)).toEqual(['Plain: tiny', 'quick, seed 4']);
    const g = parseGallery(JSON.parse(written));
    expect(g.runs.map((x) => x.description)).toEqual(['one', 'two']);
    expect(g.runs.map((x) => x.creatures)).toEqual(gallery.runs.map((x) => x.creatures));

    const db = fresh('cli-import');
    const imported = cli(['--import', out, '--db', db]);
    expect(imported.code, imported.err).toBe(0);
    expect(JSON.parse(imported.out)).toMatchObject({ runs: [expect.any(Number), expect.any(Number)], titles: ['Plain: tiny', 'quick, seed 4'] });
    const a = Archive.open(db);
    try {
      expect(a.listRuns()).toHaveLength(2);
      expect(importGalleryOnFirstStart(a, out).action).toBe('already'); // the server will not import it a second time
    } finally {
      a.close();
    }
  });

  it('--keep puts the runs of an existing gallery file first, exactly as they were', () => {
    const first = join(dir, 'cli', 'first.json.gz');
    expect(cli(['--from', `${SRC}:${plainRun}:First`, '--top', String(TOP), '--out', first]).code).toBe(0);
    const both = join(dir, 'cli', 'both.json');
    const r = cli(['--keep', first, '--from', `${SRC}:${screenedRun}:Second`, '--top', String(TOP), '--out', both]);
    expect(r.err).toBe('');
    expect(r.code).toBe(0);
    expect(JSON.parse(r.out)).toMatchObject({ kept: ['First'], runs: [{ title: 'Second' }] });
    const kept = readGallery(first).gallery.runs[0];
    const g = readGallery(both).gallery;
    expect(g.runs.map((x) => x.title)).toEqual(['First', 'Second']);
    expect(g.runs[0]).toEqual(kept);
    expect(g.runs[1].creatures).toEqual(gallery.runs[1].creatures);
    // --lead: the new run first (the dashboard opens on it), the kept one unchanged after it
    const led = join(dir, 'cli', 'led.json');
    expect(cli(['--keep', first, '--lead', '--from', `${SRC}:${screenedRun}:Second`, '--top', String(TOP), '--out', led]).code).toBe(0);
    const l = readGallery(led).gallery;
    expect(l.runs.map((x) => x.title)).toEqual(['Second', 'First']);
    expect(l.runs[1]).toEqual(kept);
  });

  it('--from a kept run that was bred on since puts the longer excerpt in its place (or first, with --lead)', async () => {
    const db = fresh('bred-on');
    const archive = Archive.open(db);
    let run: number;
    try {
      const kernel = await loadNodeKernel();
      run = archive.createRun({ preset: 'quick', seed: 5, params: presetParams('quick', { population: 4, elite: 1, generations: 1 }) }).id;
      await evolve({ archive, evaluator: new InlineEvaluator(), kernel, runId: run });
    } finally {
      archive.close();
    }
    const short = join(dir, 'cli', 'short.json');
    expect(cli(['--from', `${SRC}:${plainRun}:Plain`, '--from', `${db}:${run}:Short`, '--top', String(TOP), '--out', short]).code).toBe(0);
    const again = Archive.open(db);
    try {
      again.extendRun(run, 2);
      await evolve({ archive: again, evaluator: new InlineEvaluator(), kernel: await loadNodeKernel(), runId: run });
    } finally {
      again.close();
    }
    const longer = join(dir, 'cli', 'longer.json');
    const r = cli(['--keep', short, '--from', `${db}:${run}:Bred on`, '--top', String(TOP), '--out', longer]);
    expect(r.code, r.err).toBe(0);
    expect(r.err).toMatch(/"Bred on" is the kept run "Short" \(generations 0–1 there\): it takes its place/);
    expect(JSON.parse(r.out)).toMatchObject({ kept: ['Plain'], replaced: ['Short'], runs: [{ title: 'Bred on', generations: '0–2' }] });
    const g = readGallery(longer).gallery;
    expect(g.runs.map((x) => x.title)).toEqual(['Plain', 'Bred on']);
    expect(g.runs[0]).toEqual(readGallery(short).gallery.runs[0]);
    expect(g.runs[1].generations.map((x) => x.generation)).toEqual([0, 1, 2]);
    const led = join(dir, 'cli', 'bred-led.json');
    expect(cli(['--keep', short, '--lead', '--from', `${db}:${run}:Bred on`, '--top', String(TOP), '--out', led]).code).toBe(0);
    expect(readGallery(led).gallery.runs.map((x) => x.title)).toEqual(['Bred on', 'Plain']);
    // another run of the same preset and seed is not the same run
    const other = join(dir, 'cli', 'other.json');
    const o = cli(['--keep', short, '--from', `${SRC}:${screenedRun}:Other`, '--top', String(TOP), '--out', other]);
    expect(JSON.parse(o.out)).toMatchObject({ kept: ['Plain', 'Short'], replaced: [] });
  }, 120_000);

  it('rejects bad input with a message and exit code 2', async () => {
    const bad = join(dir, 'bad.json');
    writeFileSync(bad, '[]');
    const cases: [string[], RegExp][] = [
      [[], /needs at least one --from/],
      [['--from', 'data/x.db'], /--from must be DB:RUN/],
      [['--from', `${SRC}:0`], /run id must be a positive integer/],
      [['--from', `${SRC}:1:`], /title after the run id is empty/],
      [['--from', join(dir, 'absent.db:1')], /no archive at .*absent\.db/],
      [['--from', `${SRC}:42`], /no run 42 in /],
      [['--from', `${SRC}:1`, '--from', `${SRC}:1:again`], /given twice/],
      [['--from', `${SRC}:1`, '--description', 'a', '--description', 'b'], /--description is given 2 times for 1 --from/],
      [['--from', `${SRC}:1`, '--top', 'many'], /--top must be an integer/],
      [['--from', `${SRC}:1`, '--top=1001'], /--top must be between 0 and 1000/],
      [['--import', join(dir, 'absent.json')], /no gallery file at/],
      [['--from', `${SRC}:1`, '--lead'], /--lead puts the --from runs before those of --keep FILE/],
      [['--import', bad, '--db', fresh('cli-bad')], /invalid gallery: \(gallery\): expected object/],
      [['--import', galleryFile, '--from', `${SRC}:1`], /takes no --from/],
      [['--import', galleryFile, '--keep', galleryFile], /takes no --from, --description, --top, --keep/],
      [['--from', `${SRC}:1`, '--keep', join(dir, 'absent.json')], /--keep .*absent\.json: no gallery file there/],
      [['--from', `${SRC}:1`, '--keep', bad], /--keep .*bad\.json: invalid gallery/],
      [['stray'], /no positional arguments/],
    ];
    const results = await Promise.all(cases.map(([args]) => cliAsync(args)));
    for (const [i, [args, message]] of cases.entries()) {
      const r = results[i];
      expect(r.code, `${args.join(' ')}: ${r.err}`).toBe(2);
      expect(r.err).toMatch(message);
      expect(r.err).not.toMatch(/    at /);
    }
  });
});

describe('galleryOf', () => {
  it('refuses a gallery it could not read back', () => {
    const run = { ...gallery.runs[0], creatures: gallery.runs[0].creatures.filter((c) => c.generation > 0) };
    expect(() => galleryOf([run])).toThrow(/is not in the excerpt/);
  });
});
