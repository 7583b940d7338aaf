/**
 * The gait class of an evaluation: biped, tumbler, toppler, hopper, crawler,
 * stander or other, from figures measured at every scored physics step.
 * Pure (no Node, no DOM): server/trace.ts, the gait service behind the
 * dashboard and the browser viewer all feed the same accumulator.
 *
 * Fed once per physics step from a Simulation's public state (`state`,
 * `touching`, `stepIndex`, `settleSteps`, `headIndex`, `body`): the state at
 * `settleSteps` primes it (z0, the head's start, the torso's up axis), and
 * every later state is a scored step, exactly the states the fitness scores
 * (stepIndex in (settleSteps, totalSteps]; when a guard stops a flagged
 * creature early, the state it stopped on is counted too, though the fitness
 * did not score it). Ground contact is the simulation's `touching` array,
 * what the fitness reads.
 *
 * The figures (shares of scored steps unless said otherwise):
 * - headHighest: the head is the highest box, highest by the height of its
 *   centre (ties go to the lower index);
 * - headCounted: the head at or above the threshold (1 − δ)·z0, counted as
 *   the fitness counts it (equals the result's gait.headAboveFraction);
 * - airborne: nothing touches the ground;
 * - of the grounded steps (something touches the ground):
 *   - limbsOnly: only LIMB boxes touch, at most two of them;
 *   - pair: the two LIMB boxes that touch in the most grounded steps (ties
 *     to the lower index; fewer than two when fewer limbs ever touched);
 *   - carried: the step's ground set is a non-empty subset of the pair;
 *   - pairBoth, pairSingle: the ground set is the pair itself (both down,
 *     nothing else), or one limb of the pair alone (carried = pairBoth +
 *     pairSingle when there is a pair). They decide no class: added after
 *     change 12 of docs/RESULTS.md's biped study, a biped by the rules below
 *     that stood on both feet and never lifted one, to show whether a biped
 *     steps;
 *   - bodyDown: the TORSO or the HEAD touches;
 * - torsoFlips: how often the torso's up axis at the start of scoring turned
 *   from pointing up (world-up component above 0.5) to pointing down (below
 *   −0.5) or back;
 * - distance: the head's net horizontal displacement from the start of
 *   scoring to the last scored step (m);
 * - bodyLength: the largest horizontal distance between two corners of the
 *   boxes in the initial pose (the developed body as placed, before any
 *   step), m;
 * - lastQuarterBelow: the head is below the threshold in every one of the
 *   last ⌈n/4⌉ of the n scored steps; endsBelow: it is below in the last.
 *
 * The classes, fixed before looking at any creature, checked in this order:
 * 1. biped: headHighest ≥ 80%, limbsOnly ≥ 80%, carried ≥ 80%,
 *    torsoFlips = 0, and distance ≥ bodyLength;
 * 2. tumbler: torsoFlips ≥ 2;
 * 3. toppler: lastQuarterBelow, or headCounted < 50% and endsBelow;
 * 4. hopper: airborne ≥ 30%;
 * 5. crawler: distance ≥ bodyLength, and bodyDown ≥ 50% or headHighest < 50%
 *    (the movement condition applies to both: a body lying still on its
 *    torso is not crawling, it is a stander);
 * 6. stander: distance < bodyLength;
 * 7. other: the rest (it moves, mostly off its torso and head, with the head
 *    mostly on top, but not on one pair of limbs: e.g. a four-legged walker).
 * With no scored step at all, the class is other.
 */
import type { LimbType } from './genome.ts';
import type { Box, Quat, Vec3 } from './geometry.ts';
import { qconj, rotate } from './geometry.ts';
import { STATE_STRIDE } from './kernel.ts';
import { headThreshold } from './fitness.ts';

export const GAIT_CLASSES = ['biped', 'tumbler', 'toppler', 'hopper', 'crawler', 'stander', 'other'] as const;
export type GaitClass = (typeof GAIT_CLASSES)[number];

/** The thresholds of the classes (see the module comment). */
export const GAIT_RULES = {
  bipedHeadHighest: 0.8,
  bipedLimbsOnly: 0.8,
  bipedCarried: 0.8,
  tumblerFlips: 2,
  topplerTail: 0.25,
  topplerCounted: 0.5,
  hopperAirborne: 0.3,
  crawlerBodyDown: 0.5,
  crawlerHeadHighest: 0.5,
} as const;

/** The figures of the module comment, and the class they give. */
export interface GaitSummary {
  readonly class: GaitClass;
  readonly scoredSteps: number;
  readonly groundedSteps: number;
  readonly headHighest: number;
  readonly headCounted: number;
  readonly airborne: number;
  readonly limbsOnly: number;
  readonly pair: readonly number[];
  readonly carried: number;
  readonly pairBoth: number;
  readonly pairSingle: number;
  readonly bodyDown: number;
  readonly torsoFlips: number;
  readonly distance: number;
  readonly bodyLength: number;
  readonly lastQuarterBelow: boolean;
  readonly endsBelow: boolean;
}

export type GaitFigures = Omit<GaitSummary, 'class'>;

/** The class of a set of figures (the rules of the module comment, in order). */
export function classifyGait(f: GaitFigures): GaitClass {
  const R = GAIT_RULES;
  if (f.scoredSteps === 0) return 'other';
  const moves = f.distance >= f.bodyLength;
  if (f.headHighest >= R.bipedHeadHighest && f.limbsOnly >= R.bipedLimbsOnly && f.carried >= R.bipedCarried && f.torsoFlips === 0 && moves) return 'biped';
  if (f.torsoFlips >= R.tumblerFlips) return 'tumbler';
  if (f.lastQuarterBelow || (f.headCounted < R.topplerCounted && f.endsBelow)) return 'toppler';
  if (f.airborne >= R.hopperAirborne) return 'hopper';
  if (moves && (f.bodyDown >= R.crawlerBodyDown || f.headHighest < R.crawlerHeadHighest)) return 'crawler';
  if (!moves) return 'stander';
  return 'other';
}

/** The largest horizontal (x, z) distance between two corners of the boxes (m). */
export function bodyLength(boxes: readonly Box[]): number {
  const xs: number[] = [];
  const zs: number[] = [];
  for (const b of boxes) {
    for (const sx of [-1, 1]) for (const sy of [-1, 1]) for (const sz of [-1, 1]) {
      const c = rotate(b.rotation, [sx * b.half[0], sy * b.half[1], sz * b.half[2]]);
      xs.push(b.center[0] + c[0]);
      zs.push(b.center[2] + c[2]);
    }
  }
  let best = 0;
  for (let i = 0; i < xs.length; i++) {
    for (let j = i + 1; j < xs.length; j++) {
      const dx = xs[i] - xs[j];
      const dz = zs[i] - zs[j];
      const d2 = dx * dx + dz * dz;
      if (d2 > best) best = d2;
    }
  }
  return Math.sqrt(best);
}

/** What one observed state shows. */
export interface GaitStep {
  /** The highest box by its centre's height (ties: the lower index). */
  readonly highest: number;
  /** Indices of the boxes touching the ground, ascending. */
  readonly ground: readonly number[];
  /** The head at or above (1 − δ)·z0, as the fitness counts it. */
  readonly counted: boolean;
}

/** The part of a Simulation the accumulator reads (shared/simulate.ts has it all). */
export interface GaitSource {
  readonly body: { readonly limbs: readonly { readonly type: LimbType; readonly position: Vec3; readonly rotation: Quat; readonly half: Vec3 }[] };
  readonly state: ArrayLike<number>;
  readonly touching: ArrayLike<number>;
  readonly stepIndex: number;
  readonly settleSteps: number;
  readonly headIndex: number;
  readonly params: { readonly fitness: { readonly delta: number; readonly strictThreshold?: boolean } };
}

export interface GaitSetup {
  /** Each box's type, by index. */
  readonly types: readonly LimbType[];
  readonly headIndex: number;
  /** δ of the threshold (1 − δ)·z0. */
  readonly delta: number;
  /** Counted only strictly above the threshold (the authors' code), as the fitness counts. */
  readonly strictThreshold?: boolean;
  /** See bodyLength(). */
  readonly bodyLength: number;
}

/**
 * Accumulates the figures. Either call observe(sim) after every physics step
 * (and once before the first), or, with hand-made states, prime() with the
 * state at the start of scoring and step() with each scored state. A state
 * is STATE_STRIDE numbers per box (p xyz, q xyzw, …); touching is 1 or 0 per
 * box.
 */
export class GaitAccumulator {
  private z0 = NaN;
  private threshold = NaN;
  private p0: [number, number] = [0, 0];
  private p: [number, number] = [0, 0];
  private up: Vec3 = [0, 1, 0];
  private upright = true;
  private primed = false;
  private lastObserved = -1;
  private scored = 0;
  private airborne = 0;
  private headHighest = 0;
  private counted = 0;
  private tailBelow = 0;
  private lastCounted = true;
  private flips = 0;
  /** Grounded steps per ground set, keyed by its indices joined with ','. */
  private readonly sets = new Map<string, { ids: number[]; n: number }>();

  constructor(readonly setup: GaitSetup) {}

  /** An accumulator for this simulation (its body's types and initial pose, its head, δ). */
  static for(sim: GaitSource): GaitAccumulator {
    const limbs = sim.body.limbs;
    return new GaitAccumulator({
      types: limbs.map((l) => l.type),
      headIndex: sim.headIndex,
      delta: sim.params.fitness.delta,
      strictThreshold: sim.params.fitness.strictThreshold,
      bodyLength: bodyLength(limbs.map((l) => ({ center: l.position, rotation: l.rotation, half: l.half }))),
    });
  }

  /** z0 once primed, else NaN. */
  get headStart(): number {
    return this.z0;
  }

  /** (1 − δ)·z0 once primed, else NaN. */
  get headThreshold(): number {
    return this.threshold;
  }

  /**
   * Reads the simulation's current state once per stepIndex (a repeated or
   * earlier stepIndex is ignored). Returns what the state shows from the start
   * of scoring on, null before it.
   */
  observe(sim: GaitSource): GaitStep | null {
    const k = sim.stepIndex;
    if (k <= this.lastObserved) return null;
    this.lastObserved = k;
    if (k < sim.settleSteps) return null;
    if (k === sim.settleSteps) return this.prime(sim.state, sim.touching);
    return this.step(sim.state, sim.touching);
  }

  /** The state at the start of scoring: z0, the head's start, the torso's up axis. */
  prime(state: ArrayLike<number>, touching: ArrayLike<number>): GaitStep {
    const h = this.setup.headIndex * STATE_STRIDE;
    this.z0 = state[h + 1];
    this.threshold = (1 - this.setup.delta) * this.z0;
    this.p0 = [state[h], state[h + 2]];
    this.p = [state[h], state[h + 2]];
    // the torso's up axis in its own frame
    this.up = rotate(qconj(rotationOf(state, 0)), [0, 1, 0]);
    this.upright = true;
    this.primed = true;
    return this.look(state, touching);
  }

  /** One scored state. */
  step(state: ArrayLike<number>, touching: ArrayLike<number>): GaitStep {
    if (!this.primed) throw new Error('GaitAccumulator.step() before prime()');
    const s = this.look(state, touching);
    this.scored++;
    if (s.ground.length === 0) this.airborne++;
    else {
      const key = s.ground.join(',');
      const e = this.sets.get(key);
      if (e) e.n++;
      else this.sets.set(key, { ids: [...s.ground], n: 1 });
    }
    if (s.highest === this.setup.headIndex) this.headHighest++;
    if (s.counted) {
      this.counted++;
      this.tailBelow = 0;
    } else this.tailBelow++;
    this.lastCounted = s.counted;
    const height = rotate(rotationOf(state, 0), this.up)[1];
    if (this.upright ? height < -0.5 : height > 0.5) {
      this.flips++;
      this.upright = !this.upright;
    }
    const h = this.setup.headIndex * STATE_STRIDE;
    this.p = [state[h], state[h + 2]];
    return s;
  }

  private look(state: ArrayLike<number>, touching: ArrayLike<number>): GaitStep {
    const n = this.setup.types.length;
    let highest = 0;
    for (let i = 1; i < n; i++) if (state[i * STATE_STRIDE + 1] > state[highest * STATE_STRIDE + 1]) highest = i;
    const ground: number[] = [];
    for (let i = 0; i < n; i++) if (touching[i]) ground.push(i);
    const hy = state[this.setup.headIndex * STATE_STRIDE + 1];
    return { highest, ground, counted: headThreshold(hy, this.z0, this.setup.delta, this.setup.strictThreshold) !== 0 };
  }

  /** The figures so far, and their class. */
  summary(): GaitSummary {
    const types = this.setup.types;
    const n = this.scored;
    let grounded = 0;
    const touches = new Array<number>(types.length).fill(0);
    for (const { ids, n: k } of this.sets.values()) {
      grounded += k;
      for (const i of ids) touches[i] += k;
    }
    const pair = types
      .map((t, i) => ({ i, k: touches[i], limb: t === 'LIMB' }))
      .filter((x) => x.limb && x.k > 0)
      .sort((a, b) => b.k - a.k || a.i - b.i)
      .slice(0, 2)
      .map((x) => x.i)
      .sort((a, b) => a - b);
    let limbsOnly = 0, carried = 0, pairBoth = 0, pairSingle = 0, bodyDown = 0;
    for (const { ids, n: k } of this.sets.values()) {
      if (ids.length <= 2 && ids.every((i) => types[i] === 'LIMB')) limbsOnly += k;
      if (ids.every((i) => pair.includes(i))) {
        carried += k;
        if (pair.length === 2 && ids.length === 2) pairBoth += k;
        else pairSingle += k;
      }
      if (ids.some((i) => types[i] !== 'LIMB')) bodyDown += k;
    }
    const share = (k: number, of: number) => (of > 0 ? k / of : 0);
    const dx = this.p[0] - this.p0[0];
    const dz = this.p[1] - this.p0[1];
    const figures: GaitFigures = {
      scoredSteps: n,
      groundedSteps: grounded,
      headHighest: share(this.headHighest, n),
      headCounted: share(this.counted, n),
      airborne: share(this.airborne, n),
      limbsOnly: share(limbsOnly, grounded),
      pair,
      carried: share(carried, grounded),
      pairBoth: share(pairBoth, grounded),
      pairSingle: share(pairSingle, grounded),
      bodyDown: share(bodyDown, grounded),
      torsoFlips: this.flips,
      distance: Math.sqrt(dx * dx + dz * dz),
      bodyLength: this.setup.bodyLength,
      lastQuarterBelow: n > 0 && this.tailBelow >= Math.ceil(n * GAIT_RULES.topplerTail),
      endsBelow: n > 0 && !this.lastCounted,
    };
    return { class: classifyGait(figures), ...figures };
  }
}

function rotationOf(state: ArrayLike<number>, i: number): Quat {
  const o = i * STATE_STRIDE + 3;
  return [state[o], state[o + 1], state[o + 2], state[o + 3]];
}

const pct = (x: number) => `${(100 * x).toFixed(0)}%`;

/** One line: the class and the figures that decide it. */
export function describeGait(g: GaitSummary): string {
  const pair = g.pair.length ? `limb${g.pair.length > 1 ? 's' : ''} ${g.pair.join('+')}` : 'no limb';
  return (
    `gait: ${g.class} — head the highest box ${pct(g.headHighest)} of the time; ` +
    `of the grounded steps, ${pct(g.limbsOnly)} on at most two limbs only, ${pct(g.carried)} carried by ${pair} (${pct(g.pairBoth)} on both, ${pct(g.pairSingle)} on one alone), ${pct(g.bodyDown)} with torso or head down; ` +
    `airborne ${pct(g.airborne)}; head travelled ${(g.bodyLength > 0 ? g.distance / g.bodyLength : Infinity).toFixed(1)} body lengths (${g.bodyLength.toFixed(2)} m)`
  );
}
