/**
 * The gallery file (public/gallery.json, docs/archive.md "Gallery"): excerpts
 * of evolution runs shipped with the app and imported into an empty archive
 * on its first start, so the dashboard has evolved creatures to show at once.
 *
 * A run's excerpt holds its parameters exactly as archived (so every creature
 * replays to the bit), its per-generation statistics, and its featured
 * creatures with every ancestor back to generation 0 (so genealogy works).
 * Creatures are named by (generation, index), never by database id: ids are
 * renumbered on import. Pure zod, no Node or DOM APIs.
 */
import { z } from 'zod';
import { gaitSchema } from './api.ts';
import { evolutionParamsSchema } from './evolution.ts';
import { genomeSchema } from './genome.ts';

export const GALLERY_VERSION = 1;

const int = z.number().int();
const count = int.min(0);

/** A creature of the same run, by its place in the run. */
export const creatureRefSchema = z.object({ generation: count, index: count }).strict();
export type CreatureRef = z.infer<typeof creatureRefSchema>;

export const refKey = (r: CreatureRef) => `${r.generation}:${r.index}`;

/** Every archived field of a creature (server/archive.ts CreatureInput), parents by reference. */
export const galleryCreatureSchema = z
  .object({
    generation: count,
    index: count,
    genome: genomeSchema,
    fitness: z.number(),
    area: z.number(),
    damage: z.number(),
    steps: count,
    simSeconds: z.number(),
    limbs: count,
    gait: gaitSchema.strict(),
    flags: z.array(z.string()),
    notes: z.array(z.string()),
    parentA: creatureRefSchema.nullable(),
    parentB: creatureRefSchema.nullable(),
    operator: z.string().min(1),
    elite: z.boolean(),
    geneShareA: z.number().nullable(),
    tries: count,
    /** Why it is in the gallery ("best of generation 10"); null for a creature that is only an ancestor of featured ones. */
    featured: z.string().min(1).max(200).nullable(),
  })
  .strict();
export type GalleryCreature = z.infer<typeof galleryCreatureSchema>;

/** A row of the generations table (docs/archive.md), the best creature by reference. */
export const galleryGenerationSchema = z
  .object({
    generation: count,
    evaluated: count,
    mean: z.number(),
    sd: z.number(),
    best: z.number(),
    bestCreature: creatureRefSchema.nullable(),
    beta: z.number().nullable(),
    screeningTries: count.nullable(),
    screeningMean: z.number().nullable(),
    screeningSd: z.number().nullable(),
    complete: z.boolean(),
  })
  .strict();
export type GalleryGeneration = z.infer<typeof galleryGenerationSchema>;

/** The screening table's row (running aggregates of generation-0 screening). */
export const galleryScreeningSchema = z.object({ tries: count, flagged: count, mean: z.number(), m2: z.number().min(0) }).strict();

export const galleryRunSchema = z
  .object({
    title: z.string().trim().min(1).max(120),
    description: z.string().max(2000),
    /** Where the excerpt comes from: the run's id, status and size in the archive it was built from. */
    source: z
      .object({
        runId: int.positive(),
        status: z.string(),
        createdAt: z.iso.datetime(),
        /** Creatures in the whole run (the excerpt holds `creatures.length` of them). */
        creatures: count,
      })
      .strict(),
    preset: z.string().min(1),
    seed: int,
    /** The run's parameters as archived (the schema copies them unchanged), so replays are bit-identical; ones this version cannot read are refused. */
    params: evolutionParamsSchema,
    generations: z.array(galleryGenerationSchema),
    screening: galleryScreeningSchema.nullable(),
    /** Featured creatures and their ancestry closure, any order (import sorts them by generation). */
    creatures: z.array(galleryCreatureSchema).min(1),
  })
  .strict()
  .superRefine((run, ctx) => {
    const at = new Map<string, number>();
    run.creatures.forEach((c, i) => {
      const key = refKey(c);
      if (at.has(key)) ctx.addIssue({ code: 'custom', path: ['creatures', i], message: `creature (generation ${c.generation}, index ${c.index}) appears twice` });
      at.set(key, i);
    });
    // the closure: every parent is in the excerpt, in an earlier generation
    run.creatures.forEach((c, i) => {
      for (const k of ['parentA', 'parentB'] as const) {
        const ref = c[k];
        if (ref === null) continue;
        if (ref.generation >= c.generation) {
          ctx.addIssue({ code: 'custom', path: ['creatures', i, k], message: `a parent must be in an earlier generation than ${c.generation}, got ${ref.generation}` });
        } else if (!at.has(refKey(ref))) {
          ctx.addIssue({ code: 'custom', path: ['creatures', i, k], message: `parent (generation ${ref.generation}, index ${ref.index}) is not in the excerpt` });
        }
      }
    });
    const seen = new Set<number>();
    run.generations.forEach((g, i) => {
      if (seen.has(g.generation)) ctx.addIssue({ code: 'custom', path: ['generations', i, 'generation'], message: `generation ${g.generation} appears twice` });
      seen.add(g.generation);
      if (g.bestCreature && !at.has(refKey(g.bestCreature))) {
        ctx.addIssue({ code: 'custom', path: ['generations', i, 'bestCreature'], message: `best creature (generation ${g.bestCreature.generation}, index ${g.bestCreature.index}) is not in the excerpt` });
      }
    });
    if (run.screening && run.screening.flagged > run.screening.tries) {
      ctx.addIssue({ code: 'custom', path: ['screening', 'flagged'], message: 'must not exceed tries' });
    }
  });
export type GalleryRun = z.infer<typeof galleryRunSchema>;

export const gallerySchema = z
  .object({
    version: z.literal(GALLERY_VERSION),
    /** When the file was built (ISO time). */
    createdAt: z.iso.datetime(),
    runs: z.array(galleryRunSchema).min(1),
  })
  .strict();
export type Gallery = z.infer<typeof gallerySchema>;

export class GalleryError extends Error {
  override name = 'GalleryError';
}

/** Validates unknown data (e.g. JSON.parse output) as a gallery, or throws GalleryError naming the first wrong field. */
export function parseGallery(data: unknown): Gallery {
  const r = gallerySchema.safeParse(data);
  if (r.success) return r.data;
  const i = r.error.issues[0];
  const field = i.path.length ? i.path.map(String).join('.') : '(gallery)';
  const more = r.error.issues.length > 1 ? ` (and ${r.error.issues.length - 1} more problem${r.error.issues.length > 2 ? 's' : ''})` : '';
  throw new GalleryError(`invalid gallery: ${field}: ${i.message.replace(/^Invalid input: /, '')}${more}`);
}

/**
 * A gallery run's note in the archive: a fixed first line that marks it,
 * with the title, then the description and what the excerpt holds. The
 * dashboard reads it back with galleryNoteOf.
 */
const NOTE_PREFIX = 'Gallery: ';
export const EXCERPT_SENTENCE = 'A gallery excerpt: the featured creatures and their ancestors, not the whole run.';

export function galleryNote(run: Pick<GalleryRun, 'title' | 'description'>): string {
  return [`${NOTE_PREFIX}${run.title.replace(/\s+/g, ' ')}`, run.description.trim(), EXCERPT_SENTENCE].filter(Boolean).join('\n');
}

/** The title and description of a run imported from a gallery, null for any other run. */
export function galleryNoteOf(note: string | null): { title: string; description: string } | null {
  if (!note?.startsWith(NOTE_PREFIX)) return null;
  const lines = note.split('\n');
  const title = lines[0].slice(NOTE_PREFIX.length).trim();
  const description = lines
    .slice(1)
    .filter((l) => l !== EXCERPT_SENTENCE)
    .join('\n')
    .trim();
  return title ? { title, description } : null;
}
