/**
 * The gallery shipped in public/gallery.json.gz (docs/RESULTS.md): it must be
 * there, parse, stay small, and every creature it features must replay to
 * the stored bits with its run's parameters — what the viewer calls
 * `verified` — so a new user's first look at the app is honest. A run too
 * dear to replay whole here is sampled evenly (tests/helpers/gallery-replay.ts);
 * `tests/bench/gallery-replay.ts` replays all of it.
 */
import { existsSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { readGallery } from '../server/gallery.ts';
import { evaluationParamsFor, evolutionParamsSchema } from '../shared/evolution.ts';
import { evaluate } from '../shared/simulate.ts';
import { compareScores } from '../client/viewer/verify.ts';
import { engineFor } from './helpers/engine.ts';
import { featuredToReplay, replayCost, REPLAY_BUDGET } from './helpers/gallery-replay.ts';

const FILE = join(__dirname, '../public/gallery.json.gz');

describe('the shipped gallery', () => {
  it('exists, parses and is small', () => {
    expect(existsSync(FILE)).toBe(true);
    // a fresh clone's first start imports it all: 22 runs, 362 KB, took 3.2–3.4 s by `upright gallery --import`
    // (the process's start included) with an evolution run on both cores beside it (21 runs, 352 KB: 3.9–5.2 s); ≈ 15 KB a run;
    // 24 runs, 394 KB: 4.0–5.0 s with a replay bench on one core beside it (paper-a in ODE added 27 KB: 101 generations);
    // 25 runs, 403 KB: 3.6–4.9 s, quiet (change 23 in ODE added 8.6 KB), so the bound went from 400 KB to 450 KB
    expect(statSync(FILE).size).toBeLessThan(450_000);
    const { gallery: g } = readGallery(FILE);
    expect(g.runs.length).toBeGreaterThanOrEqual(2);
    for (const r of g.runs) expect(r.creatures.some((c) => c.featured !== null)).toBe(true);
  });

  // one test a run, each with room for a loaded machine (a run's replays take 5–60 s on a quiet one; paper-a in ODE's sample 250 s)
  const { gallery: shipped } = readGallery(FILE);
  it.each(shipped.runs.map((run) => [run.title, run] as const))('replays the featured creatures of "%s" (all, or an even sample past the budget) to their stored scores, bit for bit', async (_, run) => {
    const params = evolutionParamsSchema.parse(run.params);
    const e = await engineFor(params.sim);
    let checked = 0;
    const { creatures } = featuredToReplay(run);
    for (const c of creatures) {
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

  it('samples only the runs past the budget, evenly, always with the last generation', () => {
    for (const run of shipped.runs) {
      const params = evolutionParamsSchema.parse(run.params);
      const featured = run.creatures.filter((c) => c.featured !== null);
      const { creatures, every } = featuredToReplay(run);
      const cost = featured.reduce((a, c) => a + replayCost(params, c), 0);
      if (every === null) expect(creatures, run.title).toEqual(featured);
      else {
        expect(cost, run.title).toBeGreaterThan(REPLAY_BUDGET);
        const last = Math.max(...featured.map((c) => c.generation));
        expect(creatures.map((c) => c.generation), run.title).toContain(last);
        for (const c of creatures) expect(c.generation % every === 0 || c.generation === last, run.title).toBe(true);
      }
    }
    // a long run under a fifth of its cost: every k-th generation's best within that budget, generation 0 and the last among them
    const long = shipped.runs.reduce((a, b) => (b.generations.length > a.generations.length ? b : a));
    const longParams = evolutionParamsSchema.parse(long.params);
    const whole = long.creatures.filter((c) => c.featured !== null).reduce((a, c) => a + replayCost(longParams, c), 0);
    const { creatures, every } = featuredToReplay(long, whole / 5);
    expect(every).toBeGreaterThanOrEqual(2);
    expect(creatures.reduce((a, c) => a + replayCost(longParams, c), 0)).toBeLessThanOrEqual(whole / 5);
    const gens = creatures.map((c) => c.generation);
    expect(gens).toContain(0);
    expect(gens).toContain(long.generations.length - 1);
    expect(new Set(gens).size).toBe(gens.length);
  });
});
