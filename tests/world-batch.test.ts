/**
 * Several creatures per Rapier world (shared/world-batch.ts), as the Node
 * evaluator runs them, must give every creature exactly the result of its
 * one-creature evaluation (evaluate(), what the browser replays): every field,
 * bit for bit, whatever shares its world, whenever it joins it (a slot is
 * refilled as a creature ends) and however its neighbours end (flagged,
 * early-stopped, fallen, never simulated).
 */
import { beforeAll, describe, expect, it } from 'vitest';
import type { Engine } from '../shared/engine.ts';
import type { Connection, Genome } from '../shared/genome.ts';
import { evaluationParams } from '../shared/params.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { type EvaluationResult, evaluate } from '../shared/simulate.ts';
import { type BatchJob, MAX_CREATURES_PER_WORLD, WorldBatcher, evaluateBatched, slotGroups } from '../shared/world-batch.ts';
import { AUTHORS_DT, worldEvaluationParams, worldPriors } from '../shared/worlds.ts';
import { toExactJson } from './helpers/canonical.ts';
import { engine } from './helpers/engine.ts';
import { gene, genome } from './helpers/genomes.ts';

let e: Engine;
beforeAll(async () => {
  e = await engine();
});

type Job = Omit<BatchJob, 'tag'>;

/** Every joint driven flat out: the actuator reads a sensor with a huge weight (often flagged). */
const bangBang: Connection[] = [
  [0, 6, 50],
  [1, 7, -50],
];
const drive = (g: Genome): Genome => ({ ...g, genes: g.genes.map((x) => ({ ...x, actuator: bangBang })) });

/** Evaluates the jobs alone and batched; returns both, and the indices whose results differ in any bit. */
function compare(jobs: readonly Job[], perWorld: number, creaturesPerWorld?: number) {
  const alone = jobs.map((j) => evaluate(e, j.genome, j.params, j.options));
  const batched = evaluateBatched(e, jobs, { perWorld, creaturesPerWorld });
  const differing = jobs.map((_, i) => i).filter((i) => toExactJson(batched.results[i]) !== toExactJson(alone[i]));
  const shared = batched.info.map((x) => x.shared);
  /** Creatures that joined a world that had already stepped: a slot refilled as another ended. */
  const refills = batched.info.filter((x) => x.joinedAt > 0).length;
  return { alone, batched: batched.results, shared, refills, differing };
}

const count = (rs: readonly EvaluationResult[], f: (r: EvaluationResult) => boolean) => rs.filter(f).length;

/**
 * The metric world: 48 random creatures of different lengths (generations 0–3
 * of a 1.5 s schedule, so slots refill while others run), half of them
 * driven flat out (every other one), some screened with the early stop, two that are no body at
 * all, and a mustEndUpright share.
 */
function metricJobs(): Job[] {
  const jobs: Job[] = [];
  for (let i = 0; i < 48; i++) {
    const g = randomGenome(Rng.from(5, i), e.kernel).genome;
    const params = evaluationParams({ generation: i % 4, fitness: { baseSeconds: 1.5, ...(i % 5 === 4 ? { mustEndUpright: true } : {}) } });
    const options = i % 6 === 1 ? { earlyStopBelowSeconds: 0.3, earlyStopMinScore: 0.05 } : undefined;
    jobs.push({ genome: i % 2 === 1 ? drive(g) : g, params, options });
  }
  const noHead = genome(gene('TORSO', -1), gene('LIMB', 0));
  jobs.splice(7, 0, { genome: noHead, params: evaluationParams({ fitness: { baseSeconds: 1.5 } }) });
  jobs.splice(30, 0, { genome: noHead, params: evaluationParams({ generation: 2, fitness: { baseSeconds: 1.5 } }) });
  return jobs;
}

describe('several creatures per world', () => {
  it('collision groups: each slot touches itself and the ground, never another slot', () => {
    const ground = ((1 << 15) << 16 | 0x7fff) >>> 0;
    const hits = (a: number, b: number) => ((a >>> 16) & b & 0xffff) !== 0 && ((b >>> 16) & a & 0xffff) !== 0;
    for (let s = 0; s < MAX_CREATURES_PER_WORLD; s++) {
      expect(hits(slotGroups(s), slotGroups(s))).toBe(true);
      expect(hits(slotGroups(s), ground)).toBe(true);
      for (let t = 0; t < MAX_CREATURES_PER_WORLD; t++) if (t !== s) expect(hits(slotGroups(s), slotGroups(t))).toBe(false);
    }
  });

  it('50 creatures of the metric world, 15 per world with slots refilled: every result the same bits as alone, flagged and cut short ones too', () => {
    const jobs = metricJobs();
    const { alone, shared, refills, differing } = compare(jobs, MAX_CREATURES_PER_WORLD);
    expect(differing).toEqual([]);
    expect(refills).toBeGreaterThanOrEqual(30);
    // what the comparison covered
    expect(jobs.length).toBe(50);
    expect(count(alone, (r) => r.flags.includes('invalid-body'))).toBe(2);
    expect(count(alone, (r) => r.flags.some((f) => f !== 'invalid-body' && f !== 'fell'))).toBeGreaterThanOrEqual(3); // the guards
    expect(count(alone, (r) => r.flags.includes('fell'))).toBeGreaterThanOrEqual(2);
    expect(count(alone, (r) => r.earlyStopped)).toBeGreaterThanOrEqual(2);
    expect(new Set(alone.map((r) => r.steps)).size).toBeGreaterThanOrEqual(8); // creatures end at many different steps
    expect(Math.max(...shared)).toBe(MAX_CREATURES_PER_WORLD);
    expect(count(alone, (r) => r.steps > 0 && r.flags.length === 0 && r.fitness !== 0)).toBeGreaterThan(20);
  });

  it('the same creatures 4 per world, each world freed after 6: the same bits again', () => {
    const jobs = metricJobs().slice(0, 24);
    const { differing, shared, refills } = compare(jobs, 4, 6);
    expect(differing).toEqual([]);
    expect(Math.max(...shared)).toBe(4);
    expect(refills).toBeGreaterThan(4);
  });

  it.each([
    ['its own dt', undefined],
    ["the authors' code's 1 ms", AUTHORS_DT],
  ])("12 creatures of the authors' world at %s, and 6 that end off their feet, 6 per world: the same bits as alone", (_, dt) => {
    const jobs: Job[] = Array.from({ length: 12 }, (_, i) => ({
      genome: randomGenome(Rng.from(1414, i), e.kernel, worldPriors('authors')).genome,
      params: worldEvaluationParams('authors', { sim: dt ? { dt } : {}, generation: i % 3, fitness: { baseSeconds: 0.6, perGenerationSeconds: 0.2 } }),
      options: i % 4 === 3 ? { earlyStopBelowSeconds: 0.2, earlyStopMinScore: Infinity } : undefined,
    }));
    // and 6 more that end the moment a box but their feet touches the ground (paper-b-feet-only)
    for (let i = 12; i < 18; i++) {
      jobs.push({
        genome: randomGenome(Rng.from(1414, i), e.kernel, worldPriors('authors')).genome,
        params: worldEvaluationParams('authors', { sim: dt ? { dt } : {}, generation: i % 3, fitness: { baseSeconds: 0.6, perGenerationSeconds: 0.2, footing: 'alternate', endsOffFeet: true } }),
      });
    }
    const { alone, differing, shared, refills } = compare(jobs, 6);
    expect(differing).toEqual([]);
    expect(refills).toBeGreaterThanOrEqual(6);
    // most ran their whole schedule
    expect(count(alone, (r) => r.steps === Math.round(r.schedule.seconds / jobs[0].params.sim.dt))).toBeGreaterThan(6);
    expect(count(alone, (r) => /left its feet/.test(r.notes.join(' ')))).toBeGreaterThan(1);
    expect(Math.max(...shared)).toBe(6);
  });

  it('jobs of different worlds are kept in worlds of their own, a job put alone too, and all match', () => {
    const metric = metricJobs().slice(0, 6);
    const authors: Job[] = Array.from({ length: 4 }, (_, i) => ({
      genome: randomGenome(Rng.from(99, i), e.kernel, worldPriors('authors')).genome,
      params: worldEvaluationParams('authors', { fitness: { baseSeconds: 0.3 } }),
    }));
    const jobs = [...metric, ...authors];
    const got = new Map<number, { r: EvaluationResult; shared: number }>();
    const batcher = new WorldBatcher<number>((i, r, info) => got.set(i, { r, shared: info.shared }), { perWorld: 15 });
    jobs.forEach((j, i) => batcher.add(e, { ...j, tag: i }, i === 0));
    expect(batcher.pending).toBe(jobs.length);
    expect(batcher.run()).toBe(false);
    batcher.dispose();
    expect(got.size).toBe(jobs.length);
    for (const [i, j] of jobs.entries()) expect(toExactJson(got.get(i)!.r), `job ${i}`).toBe(toExactJson(evaluate(e, j.genome, j.params, j.options)));
    expect(got.get(0)!.shared).toBe(1); // alone
    expect(Math.max(...metric.slice(1).map((_, i) => got.get(i + 1)!.shared))).toBeLessThanOrEqual(5); // never with the authors' ones
    expect(Math.max(...authors.map((_, i) => got.get(metric.length + i)!.shared))).toBe(4);
  });

  it('run(budget) returns with work left and resumes where it stopped', () => {
    const jobs = metricJobs().slice(0, 5);
    const got: EvaluationResult[] = [];
    const batcher = new WorldBatcher<number>((i, r) => (got[i] = r), { perWorld: 5 });
    jobs.forEach((j, i) => batcher.add(e, { ...j, tag: i }));
    let slices = 0;
    while (batcher.run(1)) slices++;
    batcher.dispose();
    expect(slices).toBeGreaterThan(1);
    for (const [i, j] of jobs.entries()) expect(toExactJson(got[i])).toBe(toExactJson(evaluate(e, j.genome, j.params, j.options)));
  });
});
