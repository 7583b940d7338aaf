import { beforeAll, describe, expect, it } from 'vitest';
import { crossover, grafting, lightMutation, mutate, picking, OPERATORS, applyOperator, DEFAULT_MUTATION, sideLimit } from '../shared/operators.ts';
import { DEFAULT_PRIORS, randomGenome } from '../shared/random-genome.ts';
import { genomeSchema, type Genome } from '../shared/genome.ts';
import { Rng } from '../shared/rng.ts';
import { develop } from '../shared/develop.ts';
import { checkQuality } from '../shared/quality.ts';
import { breed, evolutionParamsSchema, presetParams } from '../shared/evolution.ts';
import { Sampler } from '../shared/selection.ts';
import type { Kernel } from '../shared/kernel.ts';
import { loadNodeKernel } from '../server/node-engine.ts';

let k: Kernel;
let pool: Genome[];
beforeAll(async () => {
  k = await loadNodeKernel();
  pool = Array.from({ length: 20 }, (_, i) => randomGenome(Rng.from(3, i), k).genome);
});

const frozen = (g: Genome) => JSON.stringify(g);

describe('operators', () => {
  it('crossover copies A and takes a contiguous run of B at the same positions', () => {
    for (let i = 0; i < 50; i++) {
      const a = pool[i % 20], b = pool[(i + 7) % 20];
      const before = [frozen(a), frozen(b)];
      const { genome, shareA } = crossover(a, b, Rng.from(1, i));
      expect([frozen(a), frozen(b)]).toEqual(before); // parents untouched
      expect(genome.genes).toHaveLength(a.genes.length);
      const fromB = genome.genes.map((g, j) => JSON.stringify(g) === JSON.stringify(b.genes[j]) && JSON.stringify(g) !== JSON.stringify(a.genes[j]));
      const idx = fromB.flatMap((x, j) => (x ? [j] : []));
      if (idx.length > 1) expect(idx[idx.length - 1] - idx[0] + 1).toBe(idx.length); // contiguous
      expect(shareA).toBeGreaterThanOrEqual(0);
      expect(shareA).toBeLessThan(1);
    }
  });

  it('picking takes single genes of B', () => {
    const { genome, shareA } = picking(pool[0], pool[1], Rng.from(2));
    expect(genome.genes).toHaveLength(pool[0].genes.length);
    expect(shareA).toBeLessThan(1);
  });

  it('grafting attaches a subtree of B within the genome size limit', () => {
    for (let i = 0; i < 30; i++) {
      const { genome } = grafting(pool[i % 20], pool[(i + 3) % 20], Rng.from(4, i));
      expect(genome.genes.length).toBeLessThanOrEqual(DEFAULT_PRIORS.maxGenes);
      expect(genomeSchema.safeParse(genome).success).toBe(true);
    }
  });

  it('mutation changes the genome, keeps it schema-valid and within 4–5 genes', () => {
    let changed = 0;
    for (let i = 0; i < 100; i++) {
      const a = pool[i % 20];
      const m = mutate(a, Rng.from(5, i));
      expect(genomeSchema.safeParse(m).success).toBe(true);
      expect(m.genes.length).toBeGreaterThanOrEqual(4);
      expect(m.genes.length).toBeLessThanOrEqual(5);
      if (frozen(m) !== frozen(a)) changed++;
      const l = lightMutation(a, Rng.from(6, i));
      expect(genomeSchema.safeParse(l).success).toBe(true);
    }
    expect(changed).toBeGreaterThan(90);
  });

  it('every operator yields schema-valid genomes, and most children pass the quality checks', () => {
    for (const op of OPERATORS) {
      let viable = 0;
      for (let i = 0; i < 40; i++) {
        const { genome } = applyOperator(op, pool[i % 20], pool[(i + 5) % 20], Rng.from(7, i), DEFAULT_MUTATION, DEFAULT_PRIORS);
        expect(genomeSchema.safeParse(genome).success, op).toBe(true);
        if (checkQuality(genome, develop(genome, k)).length === 0) viable++;
      }
      expect(viable, op).toBeGreaterThan(5);
    }
  });
});

describe('size limits under mutation', () => {
  // 200 rounds of strong mutation: sides drift as far as the bounds let them.
  function drift(params: typeof DEFAULT_MUTATION): Genome {
    let g = pool[4];
    const strong = { ...params, geneRate: 1, fieldRate: 1, sizeStep: 1, geneCountRate: 0 };
    for (let i = 0; i < 200; i++) g = mutate(g, Rng.from(11, i), strong);
    return g;
  }

  it('keeps every side within the per-type limits of random initialisation', () => {
    const lim = DEFAULT_MUTATION.sizeLimits!;
    // the limits are those of the priors: limb sides 0.03..0.08 m, stretched ×6 on one axis
    expect(lim.LIMB).toEqual([0.03, 0.48]);
    expect(lim.TORSO).toEqual([0.06, 0.72]);
    expect(lim.HEAD).toEqual([0.1, 0.2]);
    const g = drift(DEFAULT_MUTATION);
    let reachedTop = false;
    for (const gene of g.genes) {
      for (const [k, side] of gene.size.entries()) {
        const [lo, hi] = sideLimit(lim[gene.type], k);
        expect(side).toBeGreaterThanOrEqual(lo);
        expect(side).toBeLessThanOrEqual(hi);
        if (side === hi) reachedTop = true;
      }
    }
    expect(reachedTop).toBe(true); // the drift is strong enough to hit a bound, so the clamp is what held it
  });

  it('runs stored without sizeLimits keep the legacy 0.01..3 m bounds (they resume identically)', () => {
    const { sizeLimits: _, ...legacy } = DEFAULT_MUTATION;
    const g = drift(legacy);
    const lim = DEFAULT_MUTATION.sizeLimits!;
    const outside = g.genes.flatMap((x) => x.size.filter((s, k) => s < sideLimit(lim[x.type], k)[0] || s > sideLimit(lim[x.type], k)[1]));
    expect(outside.length).toBeGreaterThan(0);
    for (const s of outside) expect(s >= 0.01 && s <= 3).toBe(true);
  });

  it('rejects a range whose smallest side exceeds its largest', () => {
    const p = presetParams('quick');
    const bad = { ...p, mutation: { ...p.mutation, sizeLimits: { ...p.mutation.sizeLimits!, LIMB: [0.5, 0.1] } } };
    const r = evolutionParamsSchema.safeParse(bad);
    expect(r.success).toBe(false);
    expect(r.error!.issues[0].path.join('.')).toBe('mutation.sizeLimits.LIMB');
  });
});

describe('breeding', () => {
  const params = presetParams('quick', { population: 20, elite: 2, operators: { crossover: 1, picking: 1, 'mutate-a': 1, 'mutate-b': 1, grafting: 1 } });
  const parents = () => pool.map((genome, i) => ({ id: 100 + i, genome }));
  const sampler = () => new Sampler(pool.map(() => 1 / pool.length));

  it('elites pass unchanged; every child is viable and records its operator and parents', () => {
    const ps = parents();
    const elites = [4, 9];
    const seen = new Set<string>();
    for (let i = 0; i < 20; i++) {
      const c = breed(params, 1, 1, i, ps, sampler(), elites, k);
      if (i < 2) {
        expect(c.elite).toBe(true);
        expect(c.operator).toBe('elite');
        expect(c.genome).toBe(ps[elites[i]].genome);
        expect([c.parentA, c.parentB]).toEqual([ps[elites[i]].id, ps[elites[i]].id]);
        continue;
      }
      expect(checkQuality(c.genome, develop(c.genome, k))).toEqual([]);
      seen.add(c.operator);
      const ids = ps.map((p) => p.id);
      expect(ids).toContain(c.parentA);
      expect(ids).toContain(c.parentB);
      if (c.operator === 'mutate-a' || c.operator === 'mutate-b') expect(c.parentA).toBe(c.parentB);
      expect(c.tries).toBeGreaterThanOrEqual(1);
    }
    expect(seen.size).toBeGreaterThanOrEqual(3);
  });

  it('is a pure function of (seed, generation, index) and the previous generation', () => {
    const a = breed(params, 9, 3, 7, parents(), sampler(), [], k);
    const b = breed(params, 9, 3, 7, parents(), sampler(), [], k);
    expect(JSON.stringify(a)).toBe(JSON.stringify(b));
    expect(JSON.stringify(breed(params, 9, 3, 8, parents(), sampler(), [], k))).not.toBe(JSON.stringify(a));
  });
});
