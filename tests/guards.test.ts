/**
 * Evolution exploits every bug: adversarial genomes must never score a
 * non-finite or absurd value. A blow-up ends the evaluation flagged, score 0.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import type { Engine } from '../shared/engine.ts';
import { evaluate } from '../shared/simulate.ts';
import { type EvaluationParams, evaluationParams } from '../shared/params.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import type { Connection, Genome } from '../shared/genome.ts';
import { engine } from './helpers/engine.ts';
import { loadFixture } from './helpers/fixtures.ts';
import { worldEvaluationParams, worldPriors } from '../shared/worlds.ts';
import { SIDE, TOP, gene, genome, quadruped } from './helpers/genomes.ts';

let e: Engine;
beforeAll(async () => {
  e = await engine();
});

/** Drives every joint flat out: the actuator reads a constant-ish sensor with a huge weight. */
const bangBang: Connection[] = [
  [0, 6, 50],
  [1, 7, -50],
];
const drive = (g: Genome): Genome => ({ ...g, genes: g.genes.map((x) => ({ ...x, actuator: bangBang })) });

/** Scores above this, for a few seconds of a creature a metre or two long, are physically absurd. */
const ABSURD = 1e3;

const cases: { name: string; genome: Genome; sim?: Record<string, number> }[] = [
  { name: 'huge motor force', genome: drive(quadruped()), sim: { maxMotorForce: 1e6, motorGain: 1e7 } },
  { name: 'huge motor force, large dt', genome: drive(quadruped()), sim: { maxMotorForce: 1e6, motorGain: 1e7, dt: 1 / 30 } },
  {
    name: 'tiny limbs',
    genome: drive(
      genome(gene('TORSO', -1, { size: [0.06, 0.01, 0.01] }), gene('HEAD', 0, { attach: TOP, size: [0.01, 0.01, 0.01] }), gene('LIMB', 0, { attach: SIDE, reflect: true, size: [0.03, 0.01, 0.01] })),
    ),
    sim: { maxMotorForce: 1e4 },
  },
  {
    name: 'huge limbs',
    genome: drive(genome(gene('TORSO', -1, { size: [3, 1, 1] }), gene('HEAD', 0, { attach: TOP, size: [1, 1, 1] }), gene('LIMB', 0, { attach: [0.5, -0.5], reflect: true, size: [3, 0.5, 0.5] }))),
    sim: { maxMotorForce: 1e6, motorGain: 1e7 },
  },
  {
    name: 'deep recursion, thin chain',
    genome: drive(
      genome(
        gene('TORSO', -1),
        gene('HEAD', 0, { attach: TOP }),
        gene('LIMB', 0, { attach: SIDE, reflect: true, recursion: 3, size: [0.2, 0.015, 0.015] }),
        gene('LIMB', 2, { attach: [0, -Math.PI / 2], size: [0.1, 0.01, 0.01] }),
      ),
    ),
    sim: { maxMotorForce: 1e5, motorGain: 1e6 },
  },
  { name: 'light heavy mix', genome: drive(quadruped()), sim: { density: 10, maxMotorForce: 1e5 } },
];

describe('adversarial genomes', () => {
  for (const c of cases) {
    it(`${c.name}: finite, not absurd, or flagged with score 0`, () => {
      const r = evaluate(e, c.genome, evaluationParams({ sim: c.sim, fitness: { baseSeconds: 3 } }));
      for (const v of [r.fitness, r.area, r.damage]) expect(Number.isFinite(v)).toBe(true);
      if (r.flags.length) {
        expect(r.fitness).toBe(0);
        expect(r.notes.length).toBe(r.flags.length);
      } else {
        expect(Math.abs(r.fitness)).toBeLessThan(ABSURD);
      }
    });
  }

  it('random creatures at a huge motor force never score non-finite or absurd values', () => {
    const p = evaluationParams({ sim: { maxMotorForce: 1e5, motorGain: 1e6 }, fitness: { baseSeconds: 2 } });
    for (let i = 0; i < 12; i++) {
      const r = evaluate(e, drive(randomGenome(Rng.from(31, i), e.kernel).genome), p);
      expect(Number.isFinite(r.fitness)).toBe(true);
      expect(Math.abs(r.fitness)).toBeLessThan(ABSURD);
      if (r.flags.length) expect(r.fitness).toBe(0);
    }
  });

  it('each guard fires on what it guards: speed, and lasting penetration', () => {
    // A speed limit below what any falling body reaches trips the speed guard.
    const fast = evaluate(e, quadruped(), evaluationParams({ sim: { maxLinearSpeed: 0.05 }, fitness: { baseSeconds: 2 } }));
    expect(fast.flags).toContain('runaway-speed');
    expect(fast.fitness).toBe(0);
    // Resting contact sinks a little into the ground; a zero tolerance for it, held briefly, trips the penetration guard.
    const deep = evaluate(
      e,
      quadruped(),
      evaluationParams({ sim: { maxPenetration: 1e-9, maxPenetrationSeconds: 0.05 }, fitness: { baseSeconds: 2 } }),
    );
    expect(deep.flags).toContain('interpenetration');
    expect(deep.fitness).toBe(0);
  });

  it('a hinge that comes apart is flagged: the catapult evolution found in paper-b scores 0, not 198', () => {
    const { fx, genome, params: archived } = loadFixture('catapult');
    // as archived (before the guard existed) it replays to the same exploit score...
    const unguarded = evaluate(e, genome, archived);
    expect(unguarded.fitness).toBe(fx.archivedFitness);
    expect(unguarded.fitness).toBeGreaterThan(100);
    // ...and with today's defaults the joint-failure guard ends it
    const guarded = evaluate(e, genome, { ...archived, sim: { ...archived.sim, maxJointSeparation: 0.1, maxJointTwist: 0.5 } });
    expect(guarded.flags).toEqual(['joint-failure']);
    expect(guarded.fitness).toBe(0);
    // a zero tolerance trips it on any body
    const strict = evaluate(e, quadruped(), evaluationParams({ sim: { maxJointSeparation: 1e-9 }, fitness: { baseSeconds: 2 } }));
    expect(strict.flags).toContain('joint-failure');
  });

  it('with mustEndUpright, a creature that falls and stays down scores 0, flagged fell: the toppler evolution found', () => {
    const { fx, genome, params: archived } = loadFixture('toppler');
    const plain = evaluate(e, genome, archived);
    expect(plain.fitness).toBe(fx.archivedFitness); // it replays as archived
    expect(plain.gait.headAboveFraction).toBeLessThan(0.2);
    const upright = evaluate(e, genome, { ...archived, fitness: { ...archived.fitness, mustEndUpright: true } });
    expect(upright.flags).toEqual(['fell']);
    expect(upright.fitness).toBe(0);
    expect(upright.notes[0]).toMatch(/below the threshold/);
    expect(upright.steps).toBe(plain.steps); // judged at the end, not earlier
  });

  it('mustEndUpright leaves a creature whose head ends above the threshold exactly as it was', () => {
    bothWays({ mustEndUpright: true }, 77, /below the threshold/);
  });
});

/**
 * 20 random creatures scored with and without an end rule: each one it flags scores 0 with a note
 * matching `note`, every other is left exactly as it was, and both outcomes occur (the rule is tested both ways).
 */
function bothWays(rule: Partial<EvaluationParams['fitness']>, seed: number, note: RegExp): void {
  const params = evaluationParams({ fitness: { baseSeconds: 3 } });
  const strict = { ...params, fitness: { ...params.fitness, ...rule } };
  let fell = 0, stood = 0;
  for (let i = 0; i < 20; i++) {
    const g = randomGenome(Rng.from(seed, i), e.kernel).genome;
    const a = evaluate(e, g, params);
    const b = evaluate(e, g, strict);
    if (a.flags.length) continue;
    if (b.flags.includes('fell')) {
      fell++;
      expect(b.fitness).toBe(0);
      expect(b.notes.join(' ')).toMatch(note);
    } else {
      stood++;
      expect(b).toEqual(a);
    }
  }
  expect(fell).toBeGreaterThan(0);
  expect(stood).toBeGreaterThan(0);
}

describe('mustEndOnFeet: the torso or head on the ground at the end scores 0', () => {
  it("catches change 7's best, whose torso comes to rest on the ground with its head above the threshold", () => {
    const { fx, genome, params: archived } = loadFixture('sitter');
    const plain = evaluate(e, genome, archived);
    expect(plain.fitness).toBe(fx.archivedFitness); // it replays as archived: mustEndUpright lets it through
    expect(plain.flags).toEqual([]);
    const onFeet = evaluate(e, genome, { ...archived, fitness: { ...archived.fitness, mustEndOnFeet: true } });
    expect(onFeet.flags).toEqual(['fell']);
    expect(onFeet.fitness).toBe(0);
    expect(onFeet.notes[0]).toMatch(/^it ended with its TORSO \(box 0\)/);
    expect(onFeet.steps).toBe(plain.steps); // judged at the end, not earlier
    expect(onFeet.gait).toEqual(plain.gait);
  });

  it('leaves a creature that ends with only limbs on the ground exactly as it was', () => {
    bothWays({ mustEndOnFeet: true }, 78, /(TORSO|HEAD) \(box \d+\)[^]*on the ground/);
  });
});

describe('endsOffFeet: the evaluation ends when any box but the start-feet touches the ground', () => {
  it('ends there with exactly the result of an evaluation scheduled to stop at that step, and a note naming the box', () => {
    const dt = 0.004;
    const at = (seconds: number, endsOffFeet?: boolean) =>
      worldEvaluationParams('authors', { sim: { dt }, generation: 2, fitness: { footing: 'alternate', mustEndUpright: true, mustEndOnFeet: true, endsOffFeet, baseSeconds: seconds, perGenerationSeconds: 0 } });
    let ended = 0;
    for (let i = 0; i < 16; i++) {
      const g = randomGenome(Rng.from(1717, i), e.kernel, worldPriors('authors')).genome;
      const full = evaluate(e, g, at(3));
      const r = evaluate(e, g, at(3, true));
      if (r.steps === full.steps) {
        expect(r).toEqual(full); // never off its feet: the rule changes nothing
        continue;
      }
      ended++;
      expect(r.steps).toBeLessThan(full.steps);
      const cut = evaluate(e, g, at(r.steps * dt));
      expect(cut.steps).toBe(r.steps);
      expect(r.notes[0]).toMatch(new RegExp(`^it left its feet at ${(r.steps * dt).toFixed(3)} s: its (LIMB|TORSO|HEAD) \\(box \\d+\\) touched the ground`));
      expect(r.schedule.seconds).toBe(3); // scheduled for 3 s, ended early
      expect({ ...r, notes: r.notes.slice(1), schedule: cut.schedule }).toEqual(cut);
    }
    expect(ended).toBeGreaterThan(8);
  });

  it('timeOnFeet: one that leaves its feet scores its score times the share of its scheduled scored steps before; one that keeps them, its score', () => {
    const dt = 0.004;
    const with_ = (timeOnFeet?: boolean) =>
      worldEvaluationParams('authors', { sim: { dt }, generation: 2, fitness: { footing: 'start-feet', endsOffFeet: true, timeOnFeet, baseSeconds: 3, perGenerationSeconds: 0 } });
    const settle = Math.round(with_().sim.settleSeconds / dt);
    const scheduled = Math.round(3 / dt) - settle;
    let weighed = 0;
    let kept = 0;
    for (let i = 0; i < 24; i++) {
      const g = randomGenome(Rng.from(1919, i), e.kernel, worldPriors('authors')).genome;
      const plain = evaluate(e, g, with_());
      const r = evaluate(e, g, with_(true));
      expect({ ...r, fitness: plain.fitness, notes: plain.notes }).toEqual(plain); // only the score and its note move
      expect(r.notes.slice(0, plain.notes.length)).toEqual(plain.notes);
      if (plain.steps === Math.round(3 / dt)) {
        expect(r.fitness).toBe(plain.fitness);
        if (plain.fitness > 0) kept++;
        continue;
      }
      expect(r.fitness).toBe(plain.fitness * ((plain.steps - settle) / scheduled));
      expect(r.notes[1]).toBe(`it keeps ${(100 * (plain.steps - settle) / scheduled).toFixed(1)}% of its score: ${plain.steps - settle} of its ${scheduled} scheduled scored steps came before (timeOnFeet)`);
      if (plain.fitness > 0) {
        weighed++;
        expect(r.fitness).toBeLessThan(plain.fitness);
      }
    }
    expect(weighed).toBeGreaterThan(3);
    expect(kept).toBeGreaterThan(0);
  });
});

describe("falling against walking under the paper's own fitness", () => {

  it('paper-b generation 10 scores the stepper (upright run) above the toppler (paper-b run): toppling is where the search stopped, not what the fitness prefers', () => {
    const toppler = loadFixture('toppler');
    const stepper = loadFixture('stepper');
    // both fixtures are scored under the same parameters: paper-b's printed fitness at generation 10, mustEndUpright off
    expect(stepper.params).toEqual(toppler.params);
    expect(stepper.params.fitness.mustEndUpright).toBeUndefined();
    const t = evaluate(e, toppler.genome, toppler.params);
    const s = evaluate(e, stepper.genome, stepper.params);
    expect(t.fitness).toBe(toppler.fx.archivedFitness);
    // the stepper ends upright, so without the rule it scores exactly what the upright run archived
    expect(s.fitness).toBe(stepper.fx.archivedFitness);
    expect(s.flags).toEqual([]);
    expect(s.gait.headAboveFraction).toBe(1);
    expect(s.gait.distance).toBeGreaterThan(8);
    expect(t.gait.headAboveFraction).toBeLessThan(0.2);
    expect(s.fitness).toBeGreaterThan(1.4 * t.fitness);
  });

  it('and scores the tumbler (paper-b seed 2) far above both: bounding through the air with the head often high pays more than walking', () => {
    const tumbler = loadFixture('tumbler');
    expect(tumbler.params).toEqual(loadFixture('toppler').params);
    const r = evaluate(e, tumbler.genome, tumbler.params);
    expect(r.fitness).toBe(tumbler.fx.archivedFitness);
    expect(r.fitness).toBeGreaterThan(5 * loadFixture('stepper').fx.archivedFitness);
    // it ends with its head up, so the upright preset's rule does not stop it either
    const strict = evaluate(e, tumbler.genome, { ...tumbler.params, fitness: { ...tumbler.params.fitness, mustEndUpright: true } });
    expect(strict).toEqual(r);
  });
});
