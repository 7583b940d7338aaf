/**
 * The paper's fitness on hand-built trajectories; every expected value is
 * worked out by hand in the comments.
 */
import { describe, expect, it } from 'vitest';
import { FitnessAccumulator, type Frame, type LimbMass, headThreshold } from '../shared/fitness.ts';
import { DEFAULT_FITNESS_PARAMS, type FitnessParams, evaluationParams, scheduleFor } from '../shared/params.ts';
import { STATE_STRIDE } from '../shared/kernel.ts';

const ID = [0, 0, 0, 1];
const SCHED = { seconds: 1, theta: 0.1, mu: 0.5 };

function frame(n: number, over: Partial<Frame> & { head: [number, number, number] }): Frame {
  return {
    touching: over.touching ?? new Array(n).fill(0),
    linvel: over.linvel ?? new Array(3 * n).fill(0),
    angvel: over.angvel ?? new Array(3 * n).fill(0),
    rotation: over.rotation ?? Array.from({ length: n }, () => ID).flat(),
    head: over.head,
  };
}

const headOnly: LimbMass[] = [{ type: 'HEAD', mass: 1, inertia: [1, 1, 1] }];

/** Box 0 a unit TORSO, box 1 the unit head, then `n` unit LIMB boxes. */
function torsoHeadLimbs(n: number): LimbMass[] {
  return [{ type: 'TORSO', mass: 1, inertia: [1, 1, 1] }, headOnly[0], ...Array.from({ length: n }, (): LimbMass => ({ type: 'LIMB', mass: 1, inertia: [1, 1, 1] }))];
}

function params(over: Partial<FitnessParams> = {}): FitnessParams {
  return { ...DEFAULT_FITNESS_PARAMS, damageScale: 1, ...over };
}

describe('head-height threshold T(z) (eq. 6)', () => {
  it('keeps z at or above (1 − δ)·z0 and zeroes it below', () => {
    expect(headThreshold(0.8, 1, 0.2)).toBe(0.8);
    expect(headThreshold(0.79, 1, 0.2)).toBe(0);
    expect(headThreshold(1.5, 1, 0.2)).toBe(1.5);
    expect(headThreshold(0.5, 1, 0)).toBe(0);
  });
});

describe('perpendicular area (eq. 4)', () => {
  it('a head moving 1 m along x at constant height z0 = 1 scores A = 1·(Σ 1·0.1 over 10 steps) = 1', () => {
    const acc = new FitnessAccumulator(headOnly, SCHED, params(), 0.1);
    acc.prime(frame(1, { head: [0, 1, 0] }));
    for (let i = 1; i <= 10; i++) acc.step(frame(1, { head: [i / 10, 1, 0] }));
    const r = acc.result();
    expect(r.area).toBeCloseTo(1, 12);
    expect(r.fitness).toBeCloseTo(1, 12);
    expect(r.z0).toBe(1);
    expect(r.gait.headAboveFraction).toBe(1);
    expect(r.gait.distance).toBeCloseTo(1, 12);
    expect(r.gait.headSpeed).toBeCloseTo(1, 12); // 1 m in 10 × 0.1 s
  });

  it('steps with the head below the threshold count nothing, and the height weighs each step', () => {
    // 4 steps of 0.25 m along the ground's second axis (Rapier z); heights 1, 0.5 (below 0.8), 2, 1
    const acc = new FitnessAccumulator(headOnly, SCHED, params(), 0.1);
    acc.prime(frame(1, { head: [0, 1, 0] }));
    const zs = [1, 0.5, 2, 1];
    zs.forEach((z, i) => acc.step(frame(1, { head: [0, z, 0.25 * (i + 1)] })));
    // Σ T(z) Δp = (1 + 0 + 2 + 1) · 0.25 = 1; displacement 1 → A = 1
    const r = acc.result();
    expect(r.area).toBeCloseTo(1, 12);
    expect(r.gait.headAboveFraction).toBe(0.75);
    expect(r.gait.meanHeadHeightRatio).toBeCloseTo(4.5 / 4, 12);
  });

  it('going out and back scores (almost) nothing: A = (p_n − p_0) · Σ', () => {
    const acc = new FitnessAccumulator(headOnly, SCHED, params(), 0.1);
    acc.prime(frame(1, { head: [0, 1, 0] }));
    for (const x of [0.5, 1, 0.5, 0.1]) acc.step(frame(1, { head: [x, 1, 0] }));
    // Σ = 0.1 (net), p_n − p_0 = 0.1 → A = 0.01
    expect(acc.result().area).toBeCloseTo(0.01, 12);
  });

  it("the authors' variant projects each counted step on the unit direction of the counted motion", () => {
    const acc = new FitnessAccumulator(headOnly, SCHED, params({ variant: 'authors-code' }), 0.1);
    acc.prime(frame(1, { head: [0, 1, 0] }));
    // step 1: (3, 0) at z = 1; step 2: (0, 4) at z = 2 → C = (3, 4), u = (0.6, 0.8)
    acc.step(frame(1, { head: [3, 1, 0] }));
    acc.step(frame(1, { head: [3, 2, 4] }));
    // A = 1·(3·0.6) + 2·(4·0.8) = 1.8 + 6.4 = 8.2
    expect(acc.result().area).toBeCloseTo(8.2, 12);
  });
});

describe('damage (eq. 1–3)', () => {
  const limbs: LimbMass[] = [
    { type: 'TORSO', mass: 2, inertia: [1, 2, 3] },
    { type: 'HEAD', mass: 1, inertia: [1, 1, 1] },
    { type: 'LIMB', mass: 2, inertia: [1, 1, 1] },
    { type: 'LIMB', mass: 2, inertia: [1, 1, 1] },
    { type: 'LIMB', mass: 2, inertia: [1, 1, 1] },
  ];
  const still = (head: [number, number, number] = [0, 1, 0]) => frame(5, { head });

  /** One impact: limb l falls at (0, −2, 0) then bounces at (0, 1, 0): I = −m·(−2) = 2m. */
  function impact(acc: FitnessAccumulator, l: number, m = 1) {
    const lin1 = new Array(15).fill(0);
    lin1[l * 3 + 1] = -2 * m;
    const lin2 = new Array(15).fill(0);
    lin2[l * 3 + 1] = 1;
    const touching = new Array(5).fill(0);
    touching[l] = 1;
    acc.step(frame(5, { head: [0, 1, 0], linvel: lin1 }));
    acc.step(frame(5, { head: [0, 1, 0], linvel: lin2, touching }));
  }

  it('an impact I = −m V_t·V_{t−1} above θ is damage; a limb in the air takes none', () => {
    const acc = new FitnessAccumulator(limbs, SCHED, params({ exemptLimbs: 0 }), 0.01);
    acc.prime(still());
    impact(acc, 0); // torso, m = 2: I = −2·(0·0 + (−2)(1) + 0) = 4
    const r = acc.result();
    expect(r.damageByLimb).toEqual([4, 0, 0, 0, 0]);
    expect(r.damage).toBe(4);
  });

  it('an impact at or below θ is no damage', () => {
    const acc = new FitnessAccumulator(limbs, { ...SCHED, theta: 4 }, params({ exemptLimbs: 0 }), 0.01);
    acc.prime(still());
    impact(acc, 0); // I = 4, not > θ = 4
    expect(acc.result().damage).toBe(0);
  });

  it('angular damage uses the world-frame inertia: Iω = −ω_t · J ω_{t−1}', () => {
    // torso rotated 90° about z: local x → world y; J = R diag(1,2,3) Rᵀ = diag(2, 1, 3)
    const s = Math.SQRT1_2;
    const rotation = [0, 0, s, s, ...Array.from({ length: 4 }, () => ID).flat()];
    const ang1 = new Array(15).fill(0);
    ang1[0] = 1; // ω_{t−1} = (1, 0, 0)
    const ang2 = new Array(15).fill(0);
    ang2[0] = -1; // ω_t = (−1, 0, 0)
    const touching = [1, 0, 0, 0, 0];
    const acc = new FitnessAccumulator(limbs, SCHED, params({ exemptLimbs: 0 }), 0.01);
    acc.prime(still());
    acc.step(frame(5, { head: [0, 1, 0], angvel: ang1, rotation }));
    acc.step(frame(5, { head: [0, 1, 0], angvel: ang2, rotation, touching }));
    // J ω_{t−1} = (2, 0, 0); Iω = −(−1·2) = 2 (with an unrotated torso it would be 1)
    expect(acc.result().damageByLimb[0]).toBeCloseTo(2, 12);
  });

  it('the head counts ×10, the two most damaged LIMB limbs are left out, the torso never is, and D is scaled', () => {
    const acc = new FitnessAccumulator(limbs, SCHED, params({ damageScale: 0.5 }), 0.01);
    acc.prime(still());
    impact(acc, 0, 3); // torso: I = −2·(−6·1) = 12 (the most damaged of all, not exempt)
    impact(acc, 1); // head: I = −1·(−2) = 2 → ×10 = 20
    impact(acc, 2, 1); // LIMB: 4
    impact(acc, 3, 2); // LIMB: −2·(−4) = 8   (exempt)
    impact(acc, 4, 3); // LIMB: 12             (exempt)
    const r = acc.result();
    expect(r.damageByLimb).toEqual([12, 2, 4, 8, 12]);
    expect([...r.exemptLimbs].sort()).toEqual([3, 4]);
    // D = 0.5 · (12 + 10·2 + 4) = 18
    expect(r.damage).toBe(18);
  });

  it("the authors' variant tests each axis: c = m·V_t[k]·V_{t−1}[k] < −θ adds −c/θ", () => {
    const acc = new FitnessAccumulator(limbs, SCHED, params({ variant: 'authors-code', exemptLimbs: 0 }), 0.01);
    acc.prime(still());
    impact(acc, 0); // torso m = 2: c_y = 2·1·(−2) = −4 < −0.1 → 4 / 0.1 = 40
    expect(acc.result().damageByLimb[0]).toBeCloseTo(40, 10);
  });

  it('f = A / (1 + μ D)', () => {
    const acc = new FitnessAccumulator(limbs, { ...SCHED, mu: 0.25 }, params({ exemptLimbs: 0 }), 0.1);
    acc.prime(still([0, 1, 0]));
    impact(acc, 0); // D = 4, head did not move yet
    for (let i = 1; i <= 10; i++) acc.step(still([i / 10, 1, 0])); // A = 1
    const r = acc.result();
    expect(r.area).toBeCloseTo(1, 12);
    expect(r.damage).toBe(4);
    expect(r.fitness).toBeCloseTo(1 / (1 + 0.25 * 4), 12);
  });

  it('gait: limbs touched and the share of time on at most two LIMB contacts with the body off the ground', () => {
    const acc = new FitnessAccumulator(limbs, SCHED, params(), 0.01);
    acc.prime(still());
    acc.step(frame(5, { head: [0, 1, 0], touching: [0, 0, 1, 1, 0] })); // two feet: counts
    acc.step(frame(5, { head: [0, 1, 0], touching: [0, 0, 1, 1, 1] })); // three feet: no
    acc.step(frame(5, { head: [0, 1, 0], touching: [1, 0, 1, 0, 0] })); // torso down: no
    acc.step(frame(5, { head: [0, 1, 0], touching: [0, 0, 0, 0, 0] })); // airborne: counts
    const g = acc.result().gait;
    expect(g.limbsTouched).toBe(4);
    expect(g.twoLimbSupportFraction).toBe(0.5);
  });
});

describe("the authors' code's scoring rules (MODEL.md §1b)", () => {
  it('strictThreshold: a head exactly at (1 − δ)·z0 counts under the printed ≥, not under the code\'s >', () => {
    expect(headThreshold(0.8, 1, 0.2, true)).toBe(0);
    expect(headThreshold(0.8000001, 1, 0.2, true)).toBe(0.8000001);
    const run = (strictThreshold?: boolean) => {
      const acc = new FitnessAccumulator(headOnly, SCHED, params({ strictThreshold }), 0.1);
      acc.prime(frame(1, { head: [0, 1, 0] }));
      acc.step(frame(1, { head: [1, 0.8, 0] })); // exactly at the threshold
      acc.step(frame(1, { head: [2, 1, 0] }));
      return acc.result();
    };
    // printed: Σ = 0.8·1 + 1·1 = 1.8, times the displacement 2 → 3.6; strict: only the second step, 1·1·2 = 2
    expect(run().area).toBeCloseTo(3.6, 12);
    expect(run(true).area).toBeCloseTo(2, 12);
    expect(run(true).gait.headAboveFraction).toBe(0.5);
  });

  it('maxStepMotion: a step in which the head moved 1 m or more is not counted', () => {
    const acc = new FitnessAccumulator(headOnly, SCHED, params({ maxStepMotion: 1 }), 0.1);
    acc.prime(frame(1, { head: [0, 1, 0] }));
    acc.step(frame(1, { head: [0.5, 1, 0] })); // 0.5 m: counted
    acc.step(frame(1, { head: [1.5, 1, 0] })); // 1 m: not counted (the code wants < 1 m)
    acc.step(frame(1, { head: [1.5, 1, 0.9] })); // 0.9 m: counted
    // Σ = (0.5, 0.9); p_n − p_0 = (1.5, 0.9) → A = 0.75 + 0.81 = 1.56
    const r = acc.result();
    expect(r.area).toBeCloseTo(1.56, 12);
    expect(r.gait.headAboveFraction).toBeCloseTo(2 / 3, 12);
    // a vertical jump counts as motion too (the head's whole displacement)
    const up = new FitnessAccumulator(headOnly, SCHED, params({ maxStepMotion: 1 }), 0.1);
    up.prime(frame(1, { head: [0, 1, 0] }));
    up.step(frame(1, { head: [0.1, 2.2, 0] }));
    expect(up.result().area).toBe(0);
  });

  it("footing: 'limbs' drops steps with the torso or head on the ground, 'two-limbs' also those on three or more limbs", () => {
    const limbs = torsoHeadLimbs(3);
    // four steps of 0.25 m along x at z0 = 1, on: the torso and a limb; two limbs; three limbs; nothing (a flight)
    const contacts = [[1, 0, 1, 0, 0], [0, 0, 1, 1, 0], [0, 0, 1, 1, 1], [0, 0, 0, 0, 0]];
    const run = (footing?: 'limbs' | 'two-limbs') => {
      const acc = new FitnessAccumulator(limbs, SCHED, params({ footing }), 0.1);
      acc.prime(frame(5, { head: [0, 1, 0] }));
      contacts.forEach((touching, i) => acc.step(frame(5, { head: [0.25 * (i + 1), 1, 0], touching })));
      return acc.result();
    };
    // every step: Σ = 1, p_n − p_0 = 1 → A = 1; 'limbs': steps 2–4, Σ = 0.75 → 0.75; 'two-limbs': steps 2 and 4 → 0.5
    expect(run().area).toBeCloseTo(1, 12);
    expect(run('limbs').area).toBeCloseTo(0.75, 12);
    expect(run('two-limbs').area).toBeCloseTo(0.5, 12);
    expect(run('two-limbs').gait.headAboveFraction).toBe(0.5);
  });

  // The footings that name feet, on a torso, a head and limbs 2–5. Lowest points at prime: the torso lowest of all
  // (not a LIMB), then limbs 4 and 2 tied with 5 → the feet are 4 and 2.
  const feetLimbs = torsoHeadLimbs(4);
  const FEET_BOTTOM = [-0.1, 0.9, 0.05, 0.3, 0, 0.05];
  /** Steps of 0.2 m along x at z0 = 1, on the given ground sets, primed with `bottom` as each box's lowest point. */
  const onGround = (contacts: number[][], fitness: Partial<FitnessParams>, bottom: number[] | undefined = FEET_BOTTOM) => {
    const acc = new FitnessAccumulator(feetLimbs, SCHED, params(fitness), 0.1);
    acc.prime({ ...frame(6, { head: [0, 1, 0] }), bottom });
    contacts.forEach((touching, i) => acc.step(frame(6, { head: [0.2 * (i + 1), 1, 0], touching })));
    return acc.result();
  };

  it("footing: 'start-feet' counts only steps on the two LIMB boxes lowest at prime, whichever of them is down", () => {
    // five steps, on: foot 2; feet 2 and 4; foot 4 and limb 3; limb 5 alone; foot 4 and the torso
    const contacts = [[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, 1, 0], [0, 0, 0, 1, 1, 0], [0, 0, 0, 0, 0, 1], [1, 0, 0, 0, 1, 0]];
    const run = (footing?: 'two-limbs' | 'start-feet', bottom?: number[]) => onGround(contacts, { footing }, bottom);
    // every step: A = 1; 'two-limbs': steps 1–4 (0.8); 'start-feet': steps 1 and 2 only (0.4)
    expect(run().area).toBeCloseTo(1, 12);
    expect(run('two-limbs').area).toBeCloseTo(0.8, 12);
    expect(run('start-feet').area).toBeCloseTo(0.4, 12);
    expect(run('start-feet').gait.headAboveFraction).toBe(0.4);
    // limb 5 a little lower than 2: the feet are 4 and 5, and only step 4 (on 5 alone) keeps to them
    expect(run('start-feet', [-0.1, 0.9, 0.05, 0.3, 0, 0.01]).area).toBeCloseTo(0.2, 12);
    const bare = new FitnessAccumulator(feetLimbs, SCHED, params({ footing: 'start-feet' }), 0.1);
    expect(() => bare.prime(frame(6, { head: [0, 1, 0] }))).toThrow(/lowest point/);
  });

  it("footing: 'one-foot' counts only steps on exactly one of the two start-feet, and nothing else", () => {
    // six steps, on: foot 2; feet 2 and 4 (double support); foot 4; nothing (flight); foot 4 and limb 3; foot 2 and the torso
    const contacts = [[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, 1, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 0], [0, 0, 0, 1, 1, 0], [1, 0, 1, 0, 0, 0]];
    const run = (footing?: 'start-feet' | 'one-foot', bottom?: number[]) => onGround(contacts, { footing }, bottom);
    // A = E·S with E = 1.2 m; 'start-feet': S over steps 1–4 (flight touches nothing else); 'one-foot': steps 1 and 3 only
    expect(run().area).toBeCloseTo(1.44, 12);
    expect(run('start-feet').area).toBeCloseTo(0.96, 12);
    expect(run('one-foot').area).toBeCloseTo(0.48, 12);
    const primed = new FitnessAccumulator(feetLimbs, SCHED, params({ footing: 'one-foot' }), 0.1);
    expect(primed.startFeet).toEqual([-1, -1]);
    primed.prime({ ...frame(6, { head: [0, 1, 0] }), bottom: FEET_BOTTOM });
    expect(primed.startFeet).toEqual([4, 2]);
    expect(run('one-foot').gait.headAboveFraction).toBeCloseTo(2 / 6, 12);
    // limb 5 lower than 2: the feet are 4 and 5, so step 1 (on 2) breaks the rule and step 3 (on 4) alone keeps it
    expect(run('one-foot', [-0.1, 0.9, 0.05, 0.3, 0, 0.01]).area).toBeCloseTo(0.24, 12);
    const bare = new FitnessAccumulator(feetLimbs, SCHED, params({ footing: 'one-foot' }), 0.1);
    expect(() => bare.prime(frame(6, { head: [0, 1, 0] }))).toThrow(/'one-foot' needs each box's lowest point/);
  });

  it("footing: 'alternate' scores twice the lesser of the two feet's areas, so one foot alone scores 0", () => {
    const F2 = [0, 0, 1, 0, 0, 0], F4 = [0, 0, 0, 0, 1, 0], BOTH = [0, 0, 1, 0, 1, 0], OTHER = [0, 0, 1, 1, 0, 0];
    const run = (footing: 'one-foot' | 'alternate', contacts: number[][], variant?: 'authors-code') => onGround(contacts, { footing, variant });
    // a walk: 2, both, 4, both, 2, 4 — E = 1.2 m, S on foot 2 = 0.4, on foot 4 = 0.4
    const walk = [F2, BOTH, F4, BOTH, F2, F4];
    expect(run('one-foot', walk).area).toBeCloseTo(1.2 * 0.8, 12);
    expect(run('alternate', walk).area).toBeCloseTo(2 * 1.2 * 0.4, 12);
    // uneven: three steps on 2, one on 4 → twice the lesser, foot 4's
    expect(run('alternate', [F2, F2, F4, F2, OTHER, BOTH]).area).toBeCloseTo(2 * 1.2 * 0.2, 12);
    // a vault on one foot: everything on foot 2, nothing on 4 → 0 under 'alternate', not under 'one-foot'
    const vault = [F2, F2, F2, F2, OTHER, OTHER];
    expect(run('one-foot', vault).area).toBeCloseTo(1.2 * 0.8, 12);
    expect(run('alternate', vault).area).toBe(0);
    expect(run('alternate', vault).gait.headAboveFraction).toBeCloseTo(4 / 6, 12);
    // the authors' code's area (S projected on the counted displacement), per foot: 0.2 on each → 0.4
    expect(run('alternate', [F2, BOTH, F4, OTHER, OTHER, OTHER], 'authors-code').area).toBeCloseTo(0.4, 12);
  });

  it('endsOffFeet: the first step on which any box but the two start-feet touches the ground is named, and the rule needs a footing that names feet', () => {
    const walkThenOff = (contacts: number[][], endsOffFeet?: boolean) => {
      const acc = new FitnessAccumulator(feetLimbs, SCHED, params({ footing: 'alternate', endsOffFeet }), 0.1);
      acc.prime({ ...frame(6, { head: [0, 1, 0] }), bottom: FEET_BOTTOM });
      return contacts.map((touching, i) => {
        acc.step(frame(6, { head: [0.2 * (i + 1), 1, 0], touching }));
        return acc.leftFeetOn;
      });
    };
    // on: foot 2; feet 2 and 4; nothing; foot 4; foot 4 with limbs 3 and 5 (the lower index is named); the torso
    const steps = [[0, 0, 1, 0, 0, 0], [0, 0, 1, 0, 1, 0], [0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 1, 1, 1], [1, 0, 0, 0, 0, 0]];
    expect(walkThenOff(steps, true)).toEqual([-1, -1, -1, -1, 3, 3]);
    expect(walkThenOff([steps[0], steps[5]], true)).toEqual([-1, 0]);
    expect(walkThenOff(steps)).toEqual([-1, -1, -1, -1, -1, -1]);
    expect(() => evaluationParams({ fitness: { endsOffFeet: true } })).toThrow(/endsOffFeet needs footing 'start-feet', 'one-foot', 'alternate' \(the start-feet it keeps to\), not none/);
    expect(() => evaluationParams({ fitness: { endsOffFeet: true, footing: 'two-limbs' } })).toThrow(/not 'two-limbs'/);
    expect(evaluationParams({ fitness: { endsOffFeet: true, footing: 'start-feet' } }).fitness.endsOffFeet).toBe(true);
    expect(() => new FitnessAccumulator(feetLimbs, SCHED, params({ endsOffFeet: true, footing: 'limbs' }), 0.1)).toThrow(/^fitness\.endsOffFeet needs footing/);
  });

  it('timeOnFeet: a creature that leaves its feet keeps the share of its scheduled scored steps that came before, one that keeps them keeps all', () => {
    // head 0.2 m forward a step at z0 = 1, on foot 2 and foot 4 alone in turn, 10 scored steps scheduled
    const F2 = [0, 0, 1, 0, 0, 0], F4 = [0, 0, 0, 0, 1, 0], OFF = [0, 0, 0, 1, 0, 0];
    const walk = (contacts: number[][], over: Partial<FitnessParams>) => {
      const acc = new FitnessAccumulator(feetLimbs, SCHED, params({ footing: 'alternate', endsOffFeet: true, ...over }), 0.1, 10);
      acc.prime({ ...frame(6, { head: [0, 1, 0] }), bottom: FEET_BOTTOM });
      contacts.forEach((touching, i) => acc.step(frame(6, { head: [0.2 * (i + 1), 1, 0], touching })));
      return acc.result();
    };
    // four steps on the feet, then limb 3 down on the fifth: 5 of 10 scheduled steps ran
    const fell = [F2, F4, F2, F4, OFF];
    const plain = walk(fell, {});
    // per foot: S = 2 × 0.2 = 0.4, P_n − P_0 = 1.0 → 0.4 each; area 2 · 0.4 = 0.8, no damage
    expect(plain.fitness).toBeCloseTo(0.8, 12);
    expect(walk(fell, { timeOnFeet: true }).fitness).toBeCloseTo(0.8 * 5 / 10, 12);
    expect(walk(fell, { timeOnFeet: true }).area).toBe(plain.area);
    // the whole schedule on its feet: nothing taken
    const kept = [F2, F4, F2, F4, F2, F4, F2, F4, F2, F4];
    expect(walk(kept, { timeOnFeet: true }).fitness).toBe(walk(kept, {}).fitness);
    expect(walk(kept, {}).fitness).toBeGreaterThan(0);
    expect(() => evaluationParams({ fitness: { timeOnFeet: true, footing: 'alternate' } })).toThrow(/timeOnFeet needs endsOffFeet/);
    expect(evaluationParams({ fitness: { timeOnFeet: true, endsOffFeet: true, footing: 'alternate' } }).fitness.timeOnFeet).toBe(true);
    expect(() => new FitnessAccumulator(feetLimbs, SCHED, params({ footing: 'alternate', endsOffFeet: true, timeOnFeet: true }), 0.1)).toThrow(/needs the scheduled scored steps/);
  });

  it('headOnTop drops the steps in which another box is above the head', () => {
    const limbs: LimbMass[] = [headOnly[0], { type: 'LIMB', mass: 1, inertia: [1, 1, 1] }];
    // four steps of 0.25 m along x at z0 = 1; the limb's centre at 0.5, 1.5 (above), 1 (level: the head counts), 0.2
    const limbHeights = [0.5, 1.5, 1, 0.2];
    const run = (headOnTop?: boolean) => {
      const acc = new FitnessAccumulator(limbs, SCHED, params({ headOnTop }), 0.1);
      acc.prime(frame(2, { head: [0, 1, 0] }));
      limbHeights.forEach((y, i) => {
        // box centres in the state: p xyz at the start of each STATE_STRIDE block
        const state = new Float64Array(2 * STATE_STRIDE);
        state[1] = 1;
        state[STATE_STRIDE + 1] = y;
        acc.step({ ...frame(2, { head: [0.25 * (i + 1), 1, 0] }), state });
      });
      return acc.result();
    };
    expect(run().area).toBeCloseTo(1, 12);
    expect(run(true).area).toBeCloseTo(0.75, 12);
    expect(run(true).gait.headAboveFraction).toBe(0.75);
    const bare = new FitnessAccumulator(limbs, SCHED, params({ headOnTop: true }), 0.1);
    bare.prime(frame(2, { head: [0, 1, 0] }));
    expect(() => bare.step(frame(2, { head: [0.1, 1, 0] }))).toThrow(/the state of every box/);
  });

  it('capHeight weighs a counted step by min(z, z0)', () => {
    // z0 = 1; steps of 0.25 m along x with the head at 1, 2 (capped to 1), 0.9 (counted as 0.9), 0.5 (below: 0)
    const run = (capHeight?: boolean) => {
      const acc = new FitnessAccumulator(headOnly, SCHED, params({ capHeight }), 0.1);
      acc.prime(frame(1, { head: [0, 1, 0] }));
      [1, 2, 0.9, 0.5].forEach((y, i) => acc.step(frame(1, { head: [0.25 * (i + 1), y, 0] })));
      return acc.result();
    };
    // A = (p_n − p_0) · Σ T Δp = 1 · 0.25 · Σ T
    expect(run().area).toBeCloseTo(0.25 * (1 + 2 + 0.9), 12);
    expect(run(true).area).toBeCloseTo(0.25 * (1 + 1 + 0.9), 12);
    expect(run(true).gait.headAboveFraction).toBe(0.75);
  });

  it("authorsAngularDamage 'vertical': only the vertical spin, with the box's body-frame moment about its own vertical axis", () => {
    const limbs: LimbMass[] = [{ type: 'TORSO', mass: 2, inertia: [1, 2, 3] }, headOnly[0]];
    const hit = (authorsAngularDamage?: 'vertical' | 'all-axes') => {
      const acc = new FitnessAccumulator(limbs, SCHED, params({ variant: 'authors-code', exemptLimbs: 0, authorsAngularDamage }), 0.01);
      acc.prime(frame(2, { head: [0, 1, 0] }));
      // spins reverse about x (by 1 rad/s) and about y (by 2 rad/s)
      acc.step(frame(2, { head: [0, 1, 0], angvel: [1, 2, 0, 0, 0, 0] }));
      acc.step(frame(2, { head: [0, 1, 0], angvel: [-1, -2, 0, 0, 0, 0], touching: [1, 0] }));
      return acc.result().damageByLimb[0];
    };
    // vertical: c = I_yy·ω_y·ω'_y = 2·(−2)·2 = −8 < −θ → 8/0.1 = 80; the x spin is not tested
    expect(hit('vertical')).toBeCloseTo(80, 10);
    // all axes (unrotated, J = diag(1, 2, 3)): 1·1/0.1 + 8/0.1 = 90
    expect(hit('all-axes')).toBeCloseTo(90, 10);
    expect(hit(undefined)).toBeCloseTo(90, 10);
  });
});

describe('per-generation schedule', () => {
  it('T_g = 7.5 + 0.5 g s, θ_g = 0.1 (1 − g/100)² + 1e-6, μ_g = 0.5 + 0.15 g', () => {
    const f = DEFAULT_FITNESS_PARAMS;
    expect(scheduleFor(f, 0)).toEqual({ seconds: 7.5, theta: 0.1 + 1e-6, mu: 0.5 });
    const g50 = scheduleFor(f, 50);
    expect(g50.seconds).toBe(32.5);
    expect(g50.theta).toBeCloseTo(0.025 + 1e-6, 15);
    expect(g50.mu).toBeCloseTo(8, 12);
    // the authors' form (g − 100)²·1e-5 + 1e-6 agrees
    expect(scheduleFor(f, 91).theta).toBeCloseTo((91 - 100) ** 2 * 1e-5 + 1e-6, 15);
    expect(scheduleFor(f, 100).theta).toBe(1e-6);
    expect(scheduleFor(f, 120).theta).toBe(1e-6); // stays at the floor past the plan
  });
});
