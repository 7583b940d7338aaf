/**
 * The gait classifier (shared/gait.ts) on hand-built step sequences: a biped,
 * each other class, the 80% boundaries of the biped rules and the edges of
 * the others. The fixture creatures' classes are in tests/trace.test.ts.
 */
import { describe, expect, it } from 'vitest';
import { GaitAccumulator, type GaitSummary, bodyLength, classifyGait } from '../shared/gait.ts';
import type { LimbType } from '../shared/genome.ts';
import { STATE_STRIDE } from '../shared/kernel.ts';
import type { Quat } from '../shared/geometry.ts';

/** Box 0 torso, 1 head, 2–5 limbs. */
const TYPES: LimbType[] = ['TORSO', 'HEAD', 'LIMB', 'LIMB', 'LIMB', 'LIMB'];
const HEAD = 1;
const UPRIGHT: Quat = [0, 0, 0, 1];
const FLIPPED: Quat = [1, 0, 0, 0]; // half a turn about x: the torso's up axis points down

/** One state: which boxes touch the ground, the head's height (1 at the start), whether the head is on top, the torso's rotation. */
interface Frame {
  ground: number[];
  headY?: number;
  /** The head is the highest box (default); otherwise limb 2 rises above it. */
  headOnTop?: boolean;
  torso?: Quat;
}

const stand = (ground: number[], more: Partial<Frame> = {}): Frame => ({ ground, ...more });
const times = (k: number, f: Frame): Frame[] => Array.from({ length: k }, () => f);

/**
 * Primes an accumulator with an upright start (head at height 1, threshold 0.8),
 * then feeds the frames as scored steps, the head moving `travel` metres along x
 * in equal steps; the body is `length` long.
 */
function measure(frames: Frame[], travel = 2, length = 1): GaitSummary {
  const n = TYPES.length;
  const acc = new GaitAccumulator({ types: TYPES, headIndex: HEAD, delta: 0.2, bodyLength: length });
  const state = (f: Frame, x: number) => {
    const s = new Float64Array(n * STATE_STRIDE);
    for (let i = 0; i < n; i++) {
      const o = i * STATE_STRIDE;
      s[o] = x;
      s[o + 1] = i === HEAD ? (f.headY ?? 1) : 0.5;
      s[o + 6] = 1; // identity rotation
    }
    if (f.headOnTop === false) s[2 * STATE_STRIDE + 1] = (f.headY ?? 1) + 0.1;
    s.set(f.torso ?? UPRIGHT, 3);
    const touching = new Uint8Array(n);
    for (const g of f.ground) touching[g] = 1;
    return [s, touching] as const;
  };
  acc.prime(...state(stand([2, 3]), 0));
  frames.forEach((f, i) => acc.step(...state(f, (travel * (i + 1)) / frames.length)));
  return acc.summary();
}

/** A two-legged walk: left, both, right, both, and airborne between. */
const walk = (k: number): Frame[] => Array.from({ length: k }, (_, i) => [stand([2]), stand([2, 3]), stand([3]), stand([])][i % 4]);

describe('the biped', () => {
  it('walks on two limbs with the head on top, never turning over, at least a body length', () => {
    const g = measure(walk(100));
    expect(g).toMatchObject({ class: 'biped', scoredSteps: 100, groundedSteps: 75, headHighest: 1, limbsOnly: 1, pair: [2, 3], carried: 1, bodyDown: 0, torsoFlips: 0, airborne: 0.25 });
    expect(g.distance).toBeCloseTo(2, 12);
    expect(g.headCounted).toBe(1);
    // of its 75 grounded steps, 25 on both feet and 50 on one alone
    expect([g.pairBoth, g.pairSingle]).toEqual([25 / 75, 50 / 75]);
  });

  it('tells a biped that steps from one that stands on both feet throughout (figures that decide no class)', () => {
    const still = measure(times(100, stand([2, 3])));
    expect(still).toMatchObject({ class: 'biped', carried: 1, pairBoth: 1, pairSingle: 0 });
    // a third limb down, or the torso, is neither
    const mixed = measure([...times(50, stand([2, 3])), ...times(25, stand([2])), ...times(25, stand([2, 3, 4]))]);
    expect(mixed.pair).toEqual([2, 3]);
    expect([mixed.pairBoth, mixed.pairSingle, mixed.carried]).toEqual([0.5, 0.25, 0.75]);
  });

  it('needs the head the highest box in at least 80% of the scored steps: exactly 80% passes, one step less does not', () => {
    const at = (low: number) => measure([...times(100 - low, stand([2])), ...times(low, stand([3], { headOnTop: false }))]);
    expect(at(20)).toMatchObject({ class: 'biped', headHighest: 0.8 });
    const below = at(21);
    expect(below.headHighest).toBe(0.79);
    expect(below.class).toBe('other'); // it moves, on two limbs, head mostly on top: none of the other classes
  });

  it('needs the same two limbs to carry at least 80% of the grounded steps, airborne steps aside', () => {
    // 80 grounded steps on limbs 2 and 3, 20 on limbs 4 and 5, 50 airborne: 80/100 of the grounded steps
    const seq = (other: number) => [...times(40, stand([2])), ...times(40, stand([3])), ...times(other, stand([4, 5])), ...times(50, stand([]))];
    expect(measure(seq(20))).toMatchObject({ class: 'biped', groundedSteps: 100, pair: [2, 3], carried: 0.8, limbsOnly: 1 });
    expect(measure([...seq(20), stand([4])])).toMatchObject({ class: 'hopper', carried: 80 / 101 }); // one more grounded step off the pair; airborne 50/151
  });

  it('the pair is the two limbs most often on the ground (ties to the lower index), and a step on both of them is carried', () => {
    const g = measure([...times(30, stand([4])), ...times(30, stand([5])), ...times(30, stand([4, 5])), ...times(10, stand([2]))]);
    expect(g.pair).toEqual([4, 5]);
    expect(g.carried).toBe(0.9);
    expect(g.class).toBe('biped');
    expect(measure([...times(10, stand([3])), ...times(10, stand([5])), ...times(10, stand([2]))]).pair).toEqual([2, 3]);
  });

  it('needs only limbs on the ground, at most two: three limbs at once, or the torso, do not count', () => {
    const three = measure([...times(70, stand([2, 3])), ...times(30, stand([2, 3, 4]))]);
    expect(three).toMatchObject({ limbsOnly: 0.7, carried: 0.7, class: 'other' });
    const torso = measure([...times(79, stand([2, 3])), ...times(21, stand([0, 2]))]);
    expect(torso).toMatchObject({ limbsOnly: 0.79, bodyDown: 0.21, class: 'other' });
    expect(measure([...times(80, stand([2, 3])), ...times(20, stand([0]))])).toMatchObject({ limbsOnly: 0.8, carried: 0.8, class: 'biped' });
  });

  it('needs the head to travel at least one body length: exactly one is enough', () => {
    expect(measure(walk(40), 1, 1).class).toBe('biped');
    expect(measure(walk(40), 0.99, 1).class).toBe('stander');
  });

  it('a torso that turns over once is no biped (and, once, no tumbler)', () => {
    const g = measure([...walk(48), ...times(52, stand([2], { torso: FLIPPED }))]);
    expect(g.torsoFlips).toBe(1);
    expect(g.class).toBe('other');
  });

  it('a biped that is in the air most of the time is still a biped (biped is checked first)', () => {
    expect(measure([...walk(20), ...times(80, stand([]))])).toMatchObject({ class: 'biped', airborne: 0.85 });
  });
});

describe('the other classes', () => {
  it('tumbler: the torso turns over twice or more, whatever else it does', () => {
    const g = measure([...walk(30), ...times(10, stand([], { torso: FLIPPED })), ...walk(30)]);
    expect(g).toMatchObject({ torsoFlips: 2, class: 'tumbler' });
  });

  it('toppler: the head below the threshold for the last quarter of the scored steps', () => {
    // 100 steps: the last 25 below 0.8·z0 falls; 24 below and the head counted 76% does not
    const fall = (k: number) => [...times(100 - k, stand([2, 3])), ...times(k, stand([0, 1], { headY: 0.3 }))];
    expect(measure(fall(25))).toMatchObject({ class: 'toppler', lastQuarterBelow: true, endsBelow: true, headCounted: 0.75 });
    expect(measure(fall(24))).toMatchObject({ lastQuarterBelow: false, endsBelow: true, headCounted: 0.76 });
    expect(measure(fall(24)).class).not.toBe('toppler');
  });

  it('toppler: or the head counted less than half of the time, ending below the threshold', () => {
    const low = stand([2, 3], { headY: 0.5 });
    const high = stand([2, 3]);
    const seq = (highs: number) => [...times(highs, high), ...times(80 - highs, low), ...times(10, high), ...times(10, low)];
    expect(measure(seq(39))).toMatchObject({ class: 'toppler', lastQuarterBelow: false, endsBelow: true, headCounted: 0.49 });
    // counted exactly half the time is not less than half
    expect(measure(seq(40))).toMatchObject({ headCounted: 0.5, endsBelow: true });
    expect(measure(seq(40)).class).not.toBe('toppler');
    // ending above the threshold is no toppler either
    expect(measure([...seq(39), high]).class).not.toBe('toppler');
  });

  it('hopper: in the air at least 30% of the scored steps, not a biped', () => {
    const hop = (air: number) => [...times(100 - air, stand([0, 2, 3, 4])), ...times(air, stand([]))];
    expect(measure(hop(30))).toMatchObject({ class: 'hopper', airborne: 0.3 });
    expect(measure(hop(29)).class).not.toBe('hopper');
  });

  it('crawler: torso or head on the ground in at least half of the grounded steps, moving', () => {
    const crawl = (down: number) => [...times(down, stand([0, 2])), ...times(100 - down, stand([2, 3, 4]))];
    expect(measure(crawl(50))).toMatchObject({ class: 'crawler', bodyDown: 0.5 });
    expect(measure(crawl(49)).class).toBe('other');
    // the same body lying still is a stander, not a crawler
    expect(measure(crawl(100), 0.5)).toMatchObject({ class: 'stander', bodyDown: 1 });
  });

  it('crawler: or the head the highest box less than half of the time, moving', () => {
    const low = (k: number) => [...times(k, stand([2, 3], { headOnTop: false })), ...times(100 - k, stand([2, 3]))];
    expect(measure(low(51))).toMatchObject({ class: 'crawler', headHighest: 0.49, bodyDown: 0 });
    expect(measure(low(50))).toMatchObject({ class: 'other', headHighest: 0.5 });
    expect(measure(low(51), 0.5).class).toBe('stander');
  });

  it('stander: moves less than one body length', () => {
    expect(measure(times(100, stand([2, 3, 4, 5])), 0.2, 1)).toMatchObject({ class: 'stander', headHighest: 1 });
  });

  it('other: it moves, off its torso, head on top, but on four limbs', () => {
    const g = measure(Array.from({ length: 100 }, (_, i) => stand(i % 2 ? [2, 3] : [4, 5])));
    expect(g).toMatchObject({ class: 'other', limbsOnly: 1, carried: 0.5, bodyDown: 0 });
  });

  it('with no scored step there is nothing to classify: other', () => {
    const g = measure([]);
    expect(g).toMatchObject({ class: 'other', scoredSteps: 0, airborne: 0, carried: 0, lastQuarterBelow: false, endsBelow: false });
  });

  it('classifyGait is the same function of the figures', () => {
    const g = measure(walk(100));
    const { class: c, ...figures } = g;
    expect(classifyGait(figures)).toBe(c);
    expect(classifyGait({ ...figures, torsoFlips: 2 })).toBe('tumbler');
  });
});

describe('the figures', () => {
  it('body length: the largest horizontal distance between two corners, whatever the box is turned about the vertical', () => {
    const box = { center: [0, 0.5, 0] as [number, number, number], half: [1, 0.5, 0.25] as [number, number, number] };
    expect(bodyLength([{ ...box, rotation: [0, 0, 0, 1] }])).toBeCloseTo(Math.hypot(2, 0.5), 12);
    const quarter = Math.SQRT1_2;
    expect(bodyLength([{ ...box, rotation: [0, quarter, 0, quarter] }])).toBeCloseTo(Math.hypot(2, 0.5), 12);
    // two boxes 3 m apart along z
    expect(bodyLength([{ ...box, rotation: [0, 0, 0, 1] }, { ...box, center: [0, 0.5, 3], rotation: [0, 0, 0, 1] }])).toBeCloseTo(Math.hypot(2, 3.5), 12);
  });

  it('observe() primes at the settle step, scores each later step once, and ignores a state it has seen', () => {
    const n = TYPES.length;
    const state = new Float64Array(n * STATE_STRIDE);
    for (let i = 0; i < n; i++) {
      state[i * STATE_STRIDE + 1] = i === HEAD ? 1 : 0.5;
      state[i * STATE_STRIDE + 6] = 1;
    }
    const touching = new Uint8Array(n);
    touching[2] = 1;
    const sim = {
      body: { limbs: TYPES.map((type) => ({ type, position: [0, 0.5, 0] as [number, number, number], rotation: [0, 0, 0, 1] as Quat, half: [0.5, 0.5, 0.5] as [number, number, number] })) },
      state,
      touching,
      stepIndex: 0,
      settleSteps: 2,
      headIndex: HEAD,
      params: { fitness: { delta: 0.2 } },
    };
    const acc = GaitAccumulator.for(sim);
    expect(acc.setup.bodyLength).toBeCloseTo(Math.SQRT2, 12);
    expect(acc.observe(sim)).toBeNull();
    sim.stepIndex = 2;
    expect(acc.observe(sim)).toEqual({ highest: HEAD, ground: [2], counted: true });
    expect(acc.headThreshold).toBeCloseTo(0.8, 12);
    for (const k of [3, 3, 4, 2]) {
      sim.stepIndex = k;
      acc.observe(sim);
    }
    expect(acc.summary().scoredSteps).toBe(2);
  });
});
