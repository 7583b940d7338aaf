/**
 * Named worlds (shared/worlds.ts): the authors' world's priors, mass law,
 * drop and presets, and that the metric world is what it always was.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import { AUTHORS_PRIORS, WORLDS, worldEvaluationParams } from '../shared/worlds.ts';
import { DEFAULT_PRIORS, randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { develop } from '../shared/develop.ts';
import { Simulation, evaluate } from '../shared/simulate.ts';
import { boxMass, limbMasses } from '../shared/world.ts';
import { breed, presetParams, priorsFor } from '../shared/evolution.ts';
import { sideLimit } from '../shared/operators.ts';
import { Sampler } from '../shared/selection.ts';
import { evaluationParams } from '../shared/params.ts';
import { scoreStats, statsOf } from '../server/stats.ts';
import type { Engine } from '../shared/engine.ts';
import { engine } from './helpers/engine.ts';
import { gene, genome } from './helpers/genomes.ts';

let e: Engine;
beforeAll(async () => {
  e = await engine();
});

describe("the authors' world", () => {
  it('draws every side as 0.2 + U[0, 1] m, a torso ×6 on its length and width, a limb ×6 on its width', () => {
    const stretch = AUTHORS_PRIORS.stretch!;
    let n = 0;
    for (let i = 0; i < 40; i++) {
      for (const g of randomGenome(Rng.from(4, i), e.kernel, AUTHORS_PRIORS).genome.genes) {
        g.size.forEach((side, k) => {
          const m = stretch[g.type][k];
          expect(side).toBeGreaterThanOrEqual(0.2 * m - 1e-4);
          expect(side).toBeLessThanOrEqual(1.2 * m + 1e-4);
        });
        n++;
      }
    }
    expect(n).toBeGreaterThan(150);
    expect(stretch.TORSO).toEqual([6, 1, 6]);
    expect(stretch.LIMB).toEqual([1, 1, 6]);
  });

  it('the metric priors draw the same genomes as before stretch existed (x × 6 on TORSO and LIMB)', () => {
    for (let i = 0; i < 20; i++) {
      for (const g of randomGenome(Rng.from(9, i), e.kernel, DEFAULT_PRIORS).genome.genes) {
        const [lo, hi] = DEFAULT_PRIORS.sides[g.type];
        const m = g.type === 'HEAD' ? 1 : DEFAULT_PRIORS.elongation;
        expect(g.size[0]).toBeLessThanOrEqual(hi * m + 1e-4);
        expect(g.size[1]).toBeGreaterThanOrEqual(lo - 1e-4);
        expect(g.size[1]).toBeLessThanOrEqual(hi + 1e-4);
      }
    }
  });

  it('weighs a box (l + w + h)/3 kg whatever its volume; the metric world by density', () => {
    expect(boxMass([3, 0.6, 6], { density: 1000, massLaw: 'authors' })).toBeCloseTo(3.2, 12);
    expect(boxMass([0.1, 0.2, 0.3], { density: 1000 })).toBeCloseTo(6, 12);
    const body = develop(randomGenome(Rng.from(4, 1), e.kernel, AUTHORS_PRIORS).genome, e.kernel);
    const masses = limbMasses(body, { density: 1000, massLaw: 'authors' });
    body.limbs.forEach((l, i) => expect(masses[i].mass).toBeCloseTo((l.size[0] + l.size[1] + l.size[2]) / 3, 12));
  });

  it('starts a creature 1 cm above the ground, and it lands', () => {
    const g = genome(gene('TORSO', -1, { size: [1.2, 0.4, 1.2], neurons: [], actuator: [] }), gene('HEAD', 0, { size: [0.4, 0.4, 0.4], attach: [0, Math.PI / 2], neurons: [], actuator: [] }));
    const params = worldEvaluationParams('authors', { fitness: { baseSeconds: 0.5, perGenerationSeconds: 0 } });
    const sim = new Simulation(e, g, params);
    try {
      const bottom = () => Math.min(...sim.body.limbs.map((_, i) => sim.box(i).center[1] - sim.body.limbs[i].half[1]));
      expect(bottom()).toBeCloseTo(0.01, 6); // Rapier stores poses in float32
      while (sim.step());
      expect(Math.abs(bottom())).toBeLessThan(0.005); // at rest on the ground
      expect(sim.flags).toEqual([]);
    } finally {
      sim.dispose();
    }
  });

  it("scores random creatures of its own without blow-ups, in the paper's f_min units", () => {
    const params = worldEvaluationParams('authors', { fitness: { baseSeconds: 2, perGenerationSeconds: 0 } });
    const results = Array.from({ length: 6 }, (_, i) => evaluate(e, randomGenome(Rng.from(12, i), e.kernel, AUTHORS_PRIORS).genome, params));
    for (const r of results) {
      expect(Number.isFinite(r.fitness)).toBe(true);
      expect(r.steps).toBe(2000); // 2 s at 1 ms
    }
    expect(results.filter((r) => r.flags.length > 0).length).toBeLessThanOrEqual(1);
  });

  it('its presets take the paper\'s printed f_min, the world\'s physics and per-side size limits; breeding keeps sides within them', () => {
    const b = presetParams('paper-b', {}, 'authors');
    expect(b.world).toBe('authors');
    expect(b.minScore).toBe(0.5);
    expect(presetParams('paper-a', {}, 'authors').minScore).toBe(10);
    expect(presetParams('paper-plain', {}, 'authors').minScore).toBeNull();
    expect(b.sim).toMatchObject(WORLDS.authors.sim);
    expect(b.fitness).toMatchObject(WORLDS.authors.fitness);
    expect(priorsFor(b)).toBe(AUTHORS_PRIORS);
    expect(sideLimit(b.mutation.sizeLimits!.LIMB, 2)).toEqual([0.2, 7.2]);
    expect(sideLimit(b.mutation.sizeLimits!.LIMB, 0)).toEqual([0.2, 1.2]);
    const parents = Array.from({ length: 10 }, (_, i) => ({ id: i + 1, genome: randomGenome(Rng.from(21, i), e.kernel, AUTHORS_PRIORS).genome }));
    const sampler = new Sampler(parents.map(() => 1));
    for (let i = 2; i < 40; i++) {
      const child = breed(b, 5, 1, i, parents, sampler, [0, 1], e.kernel);
      for (const g of child.genome.genes) {
        g.size.forEach((side, k) => {
          const [lo, hi] = sideLimit(b.mutation.sizeLimits![g.type], k);
          expect(side).toBeGreaterThanOrEqual(lo);
          expect(side).toBeLessThanOrEqual(hi);
        });
      }
    }
  });
});

describe('the metric world', () => {
  it('is what every preset was before worlds: no world field, none of the new parameters', () => {
    const p = presetParams('paper-b');
    expect(p.world).toBeUndefined();
    expect(p.minScore).toBe(0.05);
    for (const k of ['massLaw', 'contactNaturalFrequency', 'dropHeight']) expect(p.sim).not.toHaveProperty(k);
    for (const k of ['maxStepMotion', 'strictThreshold', 'authorsAngularDamage']) expect(p.fitness).not.toHaveProperty(k);
    expect(worldEvaluationParams('metric')).toEqual(evaluationParams());
  });
});

describe('stats', () => {
  it('mean, population sd, median, max, shares at the thresholds, flagged', () => {
    const s = scoreStats([0, 0.5, 1, 12], 1);
    expect(s.count).toBe(4);
    expect(s.mean).toBeCloseTo(13.5 / 4, 12);
    expect(s.sd).toBeCloseTo(Math.sqrt([0, 0.5, 1, 12].reduce((a, x) => a + (x - 3.375) ** 2, 0) / 4), 12);
    expect(s.median).toBe(0.75);
    expect(s.max).toBe(12);
    expect(s.shareAtLeast).toEqual({ '0.5': 0.75, '10': 0.25 });
    expect(s.flagged).toBe(1);
  });

  it('counts the flagged creatures by flag, each once per kind, so falls are told from blow-ups', () => {
    const s = statsOf([
      { fitness: 0, flags: ['fell'] },
      { fitness: 0, flags: ['non-finite', 'runaway'] },
      { fitness: 2, flags: [] },
      { fitness: 0, flags: ['fell', 'fell'] },
    ]);
    expect(s.flagged).toBe(3);
    expect(s.flaggedBy).toEqual({ fell: 2, 'non-finite': 1, runaway: 1 });
    expect(s.mean).toBe(0.5);
    expect(statsOf([{ fitness: 1, flags: [] }]).flaggedBy).toEqual({});
  });
});

describe('upright stats', () => {
  it('prints the figures as JSON, and rejects bad options with what is wrong', async () => {
    const { execFileSync, spawnSync } = await import('node:child_process');
    const bin = new URL('../bin/upright', import.meta.url).pathname;
    const out = JSON.parse(execFileSync(bin, ['stats', '--preset', 'quick', '--random', '6', '--seed', '3', '--workers', '1', '--json'], { encoding: 'utf8' }));
    expect(out).toMatchObject({ preset: 'quick', world: 'metric', engine: 'rapier', seed: 3, generation: 0, count: 6 });
    for (const k of ['mean', 'sd', 'median', 'max', 'flagged']) expect(Number.isFinite(out[k])).toBe(true);
    expect(Object.keys(out.shareAtLeast).sort()).toEqual(['0.5', '10']);
    // under an end rule most random creatures fall, and the figures say so apart from any blow-up
    const feet = JSON.parse(execFileSync(bin, ['stats', '--preset', 'paper-b-feet-only', '--world', 'authors', '--set', 'sim.dt=0.004', '--random', '12', '--seed', '3', '--workers', '1', '--json'], { encoding: 'utf8' }));
    expect(feet.flagged).toBeGreaterThan(5);
    expect(feet.flaggedBy.fell).toBeGreaterThan(5);
    expect(feet.flaggedBy.fell).toBeLessThanOrEqual(feet.flagged);
    const bad = (args: string[]) => spawnSync(bin, ['stats', ...args], { encoding: 'utf8' });
    for (const [args, message] of [
      [['--preset', 'quick'], /--random is required/],
      [['--preset', 'quick', '--random', '3', '--world', 'mars'], /unknown world "mars"/],
      [['--preset', 'quick', '--random', '3', '--engine', 'bullet'], /--engine must be rapier, ode-wasm or ode/],
      [['--preset', 'quick', '--random', '3', '--set', 'sim.dt=5'], /sim\.dt: Too big/],
    ] as const) {
      const r = bad([...args]);
      expect(r.status).toBe(2);
      expect(r.stderr).toMatch(message);
    }
  }, 60_000);
});
