/**
 * The gallery shipped in public/gallery.json.gz (docs/RESULTS.md): it must be
 * there, parse, stay small, and every creature it features must replay to
 * the stored bits with its run's parameters — what the viewer calls
 * `verified` — so a new user's first look at the app is honest.
 */
import { existsSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { readGallery } from '../server/gallery.ts';
import { evaluationParamsFor, evolutionParamsSchema } from '../shared/evolution.ts';
import { evaluate } from '../shared/simulate.ts';
import { compareScores } from '../client/viewer/verify.ts';
import { engineFor } from './helpers/engine.ts';

const FILE = join(__dirname, '../public/gallery.json.gz');

describe('the shipped gallery', () => {
  it('exists, parses and is small', () => {
    expect(existsSync(FILE)).toBe(true);
    // a fresh clone's first start imports it all: 22 runs, 362 KB, took 3.2–3.4 s by `upright gallery --import`
    // (the process's start included) with an evolution run on both cores beside it (21 runs, 352 KB: 3.9–5.2 s); ≈ 15 KB a run
    expect(statSync(FILE).size).toBeLessThan(400_000);
    const { gallery: g } = readGallery(FILE);
    expect(g.runs.length).toBeGreaterThanOrEqual(2);
    for (const r of g.runs) expect(r.creatures.some((c) => c.featured !== null)).toBe(true);
  });

  // one test a run, each with room for a loaded machine (a run's replays take 5–60 s on a quiet one)
  const { gallery: shipped } = readGallery(FILE);
  it.each(shipped.runs.map((run) => [run.title, run] as const))('replays every featured creature of "%s" to its stored score, bit for bit', async (_, run) => {
    const params = evolutionParamsSchema.parse(run.params);
    const e = await engineFor(params.sim);
    let checked = 0;
    for (const c of run.creatures.filter((x) => x.featured !== null)) {
      const r = evaluate(e, c.genome, evaluationParamsFor(params, c.generation));
      const why = `${run.title}, ${c.featured}`;
      expect(compareScores(c, r).verdict, why).toBe('verified');
      expect([r.fitness, r.area, r.damage, r.steps], why).toEqual([c.fitness, c.area, c.damage, c.steps]);
      expect(r.gait, why).toEqual(c.gait);
      expect(r.flags, why).toEqual(c.flags);
      checked++;
    }
    expect(checked).toBeGreaterThan(0);
  }, 600_000);
});
