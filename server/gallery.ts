/**
 * The gallery (shared/gallery.ts, docs/archive.md "Gallery"): built from
 * runs of an archive by `./bin/upright gallery`, imported into an archive by
 * the server on its first start, or on request.
 */
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { gunzipSync, gzipSync } from 'node:zlib';
import { fileURLToPath } from 'node:url';
import { type Archive, type CreatureRecord, creatureFields } from './archive.ts';
import {
  GALLERY_VERSION,
  type CreatureRef,
  type Gallery,
  GalleryError,
  type GalleryCreature,
  type GalleryRun,
  galleryNote,
  parseGallery,
  refKey,
} from '../shared/gallery.ts';

/** The gallery shipped with the app, resolved from this file (not the working directory). */
export const DEFAULT_GALLERY = fileURLToPath(new URL('../public/gallery.json.gz', import.meta.url));

/** A gallery file's bytes: gzip when its name ends in .gz (the shipped one: ancestors share most genes, so it packs ≈ 14×). */
export function encodeGalleryFile(path: string, text: string): Buffer {
  return path.endsWith('.gz') ? gzipSync(text, { level: 9 }) : Buffer.from(text);
}

/** Featured creatures of the last complete generation besides its best (default). */
export const DEFAULT_TOP = 5;

export interface GallerySpec {
  runId: number;
  title?: string;
  description?: string;
}

export interface BuildOptions {
  /** How many of the last complete generation's best creatures of distinct scores to feature, its best among them (default 5). */
  top?: number;
}

const ordinal = (n: number) => {
  const s = n % 100 >= 11 && n % 100 <= 13 ? 'th' : ({ 1: 'st', 2: 'nd', 3: 'rd' } as Record<number, string>)[n % 10] ?? 'th';
  return `${n}${s}`;
};

/**
 * The excerpt of one run: its complete generations' statistics, the best
 * creature of each of them and the `top` best of the last one, one per
 * distinct score (labelled with their rank in it), and every
 * ancestor of those back to generation 0. A run still evolving gives its
 * complete generations only.
 */
export function buildGalleryRun(archive: Archive, spec: GallerySpec, options: BuildOptions = {}): GalleryRun {
  const top = options.top ?? DEFAULT_TOP;
  if (!Number.isSafeInteger(top) || top < 0) throw new RangeError(`top must be an integer >= 0, got ${top}`);
  const run = archive.getRun(spec.runId);
  if (!run) throw new GalleryError(`no run ${spec.runId} in the archive`);
  const stats = archive.generationStats(run.id).filter((s) => s.complete);
  if (stats.length === 0) throw new GalleryError(`run ${run.id} has no complete generation yet: nothing to feature`);
  const last = stats[stats.length - 1].generation;

  const rows = archive.pedigree(run.id);
  const byId = new Map(rows.map((r) => [r.id, r]));
  const ref = (id: number | null): CreatureRef | null => {
    if (id === null) return null;
    const r = byId.get(id);
    if (!r) throw new GalleryError(`run ${run.id}: creature ${id} is referenced but not in the archive`);
    return { generation: r.generation, index: r.index };
  };

  // featured: the best of each complete generation, then the top of the last one
  const featured = new Map<number, string[]>();
  const feature = (id: number, label: string) => featured.set(id, [...(featured.get(id) ?? []), label]);
  for (const s of stats) if (s.bestCreatureId !== null) feature(s.bestCreatureId, `best of generation ${s.generation}`);
  // Distinct scores only: a converged generation is full of copies of one creature, and of
  // mutants whose changes do nothing (a bit-identical score is the same movement).
  const lastBest = stats[stats.length - 1].bestCreatureId;
  const ranked = archive.queryCreatures(run.id, { generation: last, sort: 'fitness', order: 'desc' });
  const scores = new Set(ranked.filter((c) => c.id === lastBest).map((c) => c.fitness));
  for (const [rank, c] of ranked.entries()) {
    if (scores.size >= top) break;
    if (c.id === lastBest || scores.has(c.fitness)) continue;
    scores.add(c.fitness);
    feature(c.id, `${ordinal(rank + 1)} of generation ${last}`);
  }

  // their ancestry closure
  const included = new Set<number>();
  const stack = [...featured.keys()];
  while (stack.length) {
    const id = stack.pop()!;
    if (included.has(id)) continue;
    const r = byId.get(id);
    if (!r) throw new GalleryError(`run ${run.id}: creature ${id} is referenced but not in the archive`);
    included.add(id);
    for (const p of [r.parentA, r.parentB]) if (p !== null && !included.has(p)) stack.push(p);
  }

  const creatures: GalleryCreature[] = [...included]
    .map((id) => archive.getCreature(id)!)
    .sort((a, b) => a.generation - b.generation || a.index - b.index)
    .map((c) => galleryCreature(c, ref, featured.get(c.id)?.join(', ') ?? null));

  const p = run.params;
  return {
    title: spec.title?.trim() || `${run.preset}, seed ${run.seed}`,
    description:
      spec.description?.trim() ||
      `Run ${run.id} of preset ${run.preset} (population ${p.population}, ${p.generations} generations bred), ` +
        `generations 0–${last}: the best creature of each generation and the ${top} best distinct scores of generation ${last}, with their ancestors.`,
    source: { runId: run.id, status: run.status, createdAt: run.createdAt, creatures: archive.countCreatures(run.id) },
    preset: run.preset,
    seed: run.seed,
    params: p,
    generations: stats.map((s) => ({
      generation: s.generation,
      evaluated: s.evaluated,
      mean: s.mean,
      sd: s.sd,
      best: s.best,
      bestCreature: s.bestCreatureId === null ? null : ref(s.bestCreatureId),
      beta: s.beta,
      screeningTries: s.screeningTries,
      screeningMean: s.screeningMean,
      screeningSd: s.screeningSd,
      complete: s.complete,
    })),
    screening: archive.screeningAggregate(run.id),
    creatures,
  };
}

function galleryCreature(c: CreatureRecord, ref: (id: number | null) => CreatureRef | null, featured: string | null): GalleryCreature {
  return { ...creatureFields(c), genome: c.genome as GalleryCreature['genome'], parentA: ref(c.parentA), parentB: ref(c.parentB), featured };
}

/** A gallery of the given runs, checked against the schema (so a file that is written can be read back). */
export function galleryOf(runs: GalleryRun[], createdAt = new Date().toISOString()): Gallery {
  return parseGallery({ version: GALLERY_VERSION, createdAt, runs });
}

/** A gallery of runs of one archive. */
export function buildGallery(archive: Archive, specs: readonly (number | GallerySpec)[], options: BuildOptions = {}): Gallery {
  return galleryOf(specs.map((s) => buildGalleryRun(archive, typeof s === 'number' ? { runId: s } : s, options)));
}

/**
 * Inserts each run of the gallery as a finished run with a note saying it is
 * an excerpt, each in one transaction (creatures in generation order, parents
 * remapped to the new ids). The runs are inserted last to first, so the
 * dashboard, which lists the newest first, shows them in the file's order.
 * Returns the new run ids in the file's order.
 */
export function importGallery(archive: Archive, gallery: Gallery): number[] {
  const ids: number[] = [];
  for (let k = gallery.runs.length - 1; k >= 0; k--) {
    const g = gallery.runs[k];
    try {
      ids.unshift(archive.transaction(() => importRun(archive, g)));
    } catch (e) {
      throw new GalleryError(`gallery run ${k} ("${g.title}"): ${(e as Error).message}`, { cause: e });
    }
  }
  return ids;
}

function importRun(archive: Archive, g: GalleryRun): number {
  const run = archive.createRun({ preset: g.preset, seed: g.seed, params: g.params, createdAt: g.source.createdAt });
  const idOf = new Map<string, number>();
  const remap = (r: CreatureRef | null) => {
    if (r === null) return null;
    const id = idOf.get(refKey(r));
    if (id === undefined) throw new GalleryError(`creature (generation ${r.generation}, index ${r.index}) is not in the excerpt`);
    return id;
  };
  const creatures = [...g.creatures].sort((a, b) => a.generation - b.generation || a.index - b.index);
  for (const c of creatures) {
    const id = archive.insertCreature({ runId: run.id, ...creatureFields(c), genome: c.genome, parentA: remap(c.parentA), parentB: remap(c.parentB) });
    idOf.set(refKey(c), id);
  }
  for (const s of g.generations) {
    archive.putGenerationStats({
      runId: run.id,
      generation: s.generation,
      evaluated: s.evaluated,
      mean: s.mean,
      sd: s.sd,
      best: s.best,
      bestCreatureId: remap(s.bestCreature),
      beta: s.beta,
      screeningTries: s.screeningTries,
      screeningMean: s.screeningMean,
      screeningSd: s.screeningSd,
      complete: s.complete,
    });
  }
  if (g.screening) archive.putScreeningAggregate(run.id, g.screening);
  archive.setRunStatus(run.id, 'finished', galleryNote(g));
  return run.id;
}

/** Reads and validates a gallery file; throws GalleryError saying what is wrong (ENOENT stays a plain error with its code). */
export function readGallery(path: string): { gallery: Gallery; sha256: string } {
  const bytes = readFileSync(path);
  let data: unknown;
  try {
    const text = path.endsWith('.gz') ? gunzipSync(bytes).toString('utf8') : bytes.toString('utf8');
    data = JSON.parse(text);
  } catch (e) {
    throw new GalleryError(`${path} is not valid ${path.endsWith('.gz') ? 'gzipped ' : ''}JSON: ${(e as Error).message}`);
  }
  const gallery = parseGallery(data);
  // of the content, not the bytes: re-indenting or a CRLF checkout is not a new gallery
  return { gallery, sha256: createHash('sha256').update(JSON.stringify(gallery)).digest('hex') };
}

/** The meta key recording what became of the gallery file with this content. */
export const galleryMetaKey = (sha256: string) => `gallery:${sha256}`;

export interface GalleryRecord {
  status: 'imported' | 'skipped';
  version: number;
  /** Run ids it was imported as (empty when skipped). */
  runs: number[];
  at: string;
  reason?: string;
}

export type FirstStartResult =
  | { action: 'imported'; runs: number[]; message: string }
  | { action: 'already' | 'skipped' | 'missing' | 'invalid'; runs: []; message: string };

/**
 * What the server does on start (docs/archive.md "Gallery"): import the
 * gallery file once per archive and per file content. A file already
 * imported (or skipped) is never imported again, whatever became of its
 * runs; an archive that has runs of its own and never had a gallery is left
 * as it is (the file is recorded as skipped). Never throws: a missing or
 * malformed file, or a failed import, is reported in the result.
 */
export function importGalleryOnFirstStart(archive: Archive, path: string): FirstStartResult {
  let read: { gallery: Gallery; sha256: string };
  try {
    read = readGallery(path);
  } catch (e) {
    if ((e as NodeJS.ErrnoException).code === 'ENOENT') return { action: 'missing', runs: [], message: `no gallery file at ${path}` };
    return { action: 'invalid', runs: [], message: `the gallery file ${path} is not imported: ${(e as Error).message}` };
  }
  const { gallery, sha256 } = read;
  const key = galleryMetaKey(sha256);
  try {
    // one transaction for the decision, the runs and the record: a crash leaves none of them
    return archive.transaction((): FirstStartResult => {
      const earlier = archive.getMeta(key);
      if (earlier !== null) {
        const r = JSON.parse(earlier) as GalleryRecord;
        return { action: 'already', runs: [], message: `the gallery ${path} was ${r.status} on ${r.at}; not importing it again` };
      }
      const hadGallery = archive.listMeta('gallery:').some((m) => (JSON.parse(m.value) as GalleryRecord).status === 'imported');
      const own = archive.listRuns().length;
      const at = new Date().toISOString();
      if (!hadGallery && own > 0) {
        const reason = `the archive already had ${own} run${own === 1 ? '' : 's'} of its own`;
        archive.setMeta(key, JSON.stringify({ status: 'skipped', version: gallery.version, runs: [], at, reason } satisfies GalleryRecord));
        return { action: 'skipped', runs: [], message: `gallery not imported: ${reason} (./bin/upright gallery --import ${path} adds it)` };
      }
      const runs = importGallery(archive, gallery);
      archive.setMeta(key, JSON.stringify({ status: 'imported', version: gallery.version, runs, at } satisfies GalleryRecord));
      return { action: 'imported', runs, message: `imported the gallery ${path}: run${runs.length === 1 ? '' : 's'} ${runs.join(', ')}` };
    });
  } catch (e) {
    return { action: 'invalid', runs: [], message: `the gallery file ${path} could not be imported: ${(e as Error).message}` };
  }
}

/** An explicit import (`./bin/upright gallery --import`): always imports, and records it so the server does not import it again. */
export function importGalleryFile(archive: Archive, path: string): { runs: number[]; sha256: string; gallery: Gallery } {
  const { gallery, sha256 } = readGallery(path);
  const runs = archive.transaction(() => {
    const ids = importGallery(archive, gallery);
    archive.setMeta(galleryMetaKey(sha256), JSON.stringify({ status: 'imported', version: gallery.version, runs: ids, at: new Date().toISOString() } satisfies GalleryRecord));
    return ids;
  });
  return { runs, sha256, gallery };
}
