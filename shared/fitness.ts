/**
 * The paper's fitness (eq. 1–6, MODEL.md §5), accumulated step by step from
 * the bodies' states, plus the gait figures of an evaluation. Pure
 * arithmetic: it gives the same bits wherever the same states come in, and it
 * can be driven by hand-built trajectories in tests.
 *
 * Axes: Rapier's y is the paper's height z; the paper's ground plane (x, y)
 * is Rapier's (x, z).
 */
import type { LimbType } from './genome.ts';
import { type FitnessParams, type GenerationSchedule, FEET_FOOTINGS, fitnessParamsIssue } from './params.ts';
import { STATE_STRIDE } from './kernel.ts';

export interface LimbMass {
  readonly type: LimbType;
  readonly mass: number;
  /** Principal moments of inertia about the limb's local axes. */
  readonly inertia: readonly [number, number, number];
}

/** One instant of the creature, flat per limb (3 numbers per vector, 4 per quaternion x y z w). */
export interface Frame {
  readonly touching: ArrayLike<boolean | number>;
  readonly linvel: ArrayLike<number>;
  readonly angvel: ArrayLike<number>;
  readonly rotation: ArrayLike<number>;
  /** Head centre, Rapier coordinates. */
  readonly head: readonly [number, number, number];
  /** The simulation's state, STATE_STRIDE numbers per box (p xyz first): read only under fitness.headOnTop. */
  readonly state?: ArrayLike<number>;
  /** Each box's lowest point (height of its lowest corner): read only under fitness.footing 'start-feet', 'one-foot' or 'alternate', at prime. */
  readonly bottom?: ArrayLike<number>;
}

export interface GaitFigures {
  /** Fraction of scored steps the area counts: the head at or above (1 − δ)·z0 (and, by the rules in force, no jump, the footing kept). */
  readonly headAboveFraction: number;
  /** Distinct limbs that touched the ground during scoring. */
  readonly limbsTouched: number;
  /** Fraction of scored steps on at most two LIMB contacts with no TORSO or HEAD contact. */
  readonly twoLimbSupportFraction: number;
  /** Net horizontal head displacement per scored second (m/s). */
  readonly headSpeed: number;
  /** Net horizontal head displacement (m). */
  readonly distance: number;
  /** Mean head height over z0. */
  readonly meanHeadHeightRatio: number;
}

export interface FitnessResult {
  readonly fitness: number;
  readonly area: number;
  /** Creature damage D after the head factor, the exemptions and the scale. */
  readonly damage: number;
  /** Unweighted damage per limb, before scaling. */
  readonly damageByLimb: readonly number[];
  /** Limbs left out of D (the most damaged LIMB limbs). */
  readonly exemptLimbs: readonly number[];
  readonly z0: number;
  readonly gait: GaitFigures;
}

/** T(z) of eq. 6; `strict`: the authors' code's h > (1 − δ)·z0. */
export function headThreshold(z: number, z0: number, delta: number, strict = false): number {
  const floor = (1 - delta) * z0;
  return (strict ? z > floor : z >= floor) ? z : 0;
}

/** J ω for a limb: rotation q (x y z w), principal inertia I, world vector w. */
function inertiaTimes(q: ArrayLike<number>, o: number, I: readonly number[], w: readonly number[]): [number, number, number] {
  const x = q[o], y = q[o + 1], z = q[o + 2], s = q[o + 3];
  // local = conj(q) w q
  let tx = 2 * (-y * w[2] + z * w[1]);
  let ty = 2 * (-z * w[0] + x * w[2]);
  let tz = 2 * (-x * w[1] + y * w[0]);
  const l0 = w[0] + s * tx + (-y * tz + z * ty);
  const l1 = w[1] + s * ty + (-z * tx + x * tz);
  const l2 = w[2] + s * tz + (-x * ty + y * tx);
  const v0 = I[0] * l0, v1 = I[1] * l1, v2 = I[2] * l2;
  // back to world: q v conj(q)
  tx = 2 * (y * v2 - z * v1);
  ty = 2 * (z * v0 - x * v2);
  tz = 2 * (x * v1 - y * v0);
  return [v0 + s * tx + (y * tz - z * ty), v1 + s * ty + (z * tx - x * tz), v2 + s * tz + (x * ty - y * tx)];
}

/** Diagonal of the world-frame inertia tensor R diag(I) Rᵀ. */
function inertiaDiagonal(q: ArrayLike<number>, o: number, I: readonly number[]): [number, number, number] {
  const x = q[o], y = q[o + 1], z = q[o + 2], w = q[o + 3];
  const r = [
    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
  ];
  const d: [number, number, number] = [0, 0, 0];
  for (let i = 0; i < 3; i++) d[i] = r[i][0] * r[i][0] * I[0] + r[i][1] * r[i][1] * I[1] + r[i][2] * r[i][2] * I[2];
  return d;
}

export class FitnessAccumulator {
  private readonly damageByLimb: number[];
  private readonly touchedEver: boolean[];
  private prevLin: Float64Array;
  private prevAng: Float64Array;
  private primed = false;
  private z0 = 0;
  private p0x = 0;
  private p0z = 0;
  private px = 0;
  private py = 0;
  private pz = 0;
  // Σ T(z_i) Δp_i, and Σ Δp_i over counted steps (authors' variant)
  private sx = 0;
  private sz = 0;
  private cx = 0;
  private cz = 0;
  /** footing 'alternate': the same four sums over the steps on each start-foot alone, [sx, sz, cx, cz] per foot. */
  private readonly byFoot = [new Float64Array(4), new Float64Array(4)];
  private steps = 0;
  private counted = 0;
  private twoLimb = 0;
  private heightSum = 0;
  private readonly headIndex: number;
  /** footing 'start-feet', 'one-foot' or 'alternate': the two LIMB boxes lowest at prime (the feet), else -1. */
  private feet: [number, number] = [-1, -1];
  /** The footing names the feet at prime; and counts a step only on one of them alone ('one-foot', 'alternate'). */
  private readonly namesFeet: boolean;
  private readonly oneFootAlone: boolean;
  /** Consecutive scored steps, up to now, with the head below the threshold. */
  headBelowSteps = 0;
  private offFeetBox = -1;

  constructor(
    private readonly limbs: readonly LimbMass[],
    private readonly schedule: GenerationSchedule,
    private readonly params: FitnessParams,
    private readonly dt: number,
    /** The scheduled scored steps (after the settle): what timeOnFeet weighs the steps before leaving the feet against. */
    private readonly scheduledSteps?: number,
  ) {
    this.damageByLimb = limbs.map(() => 0);
    this.touchedEver = limbs.map(() => false);
    this.prevLin = new Float64Array(limbs.length * 3);
    this.prevAng = new Float64Array(limbs.length * 3);
    this.headIndex = limbs.findIndex((l) => l.type === 'HEAD');
    this.oneFootAlone = params.footing === 'one-foot' || params.footing === 'alternate';
    this.namesFeet = FEET_FOOTINGS.includes(params.footing ?? '');
    const issue = fitnessParamsIssue(params);
    if (issue) throw new Error(`fitness.${issue.message}`);
    if (params.timeOnFeet && !(scheduledSteps !== undefined && scheduledSteps > 0)) throw new Error('fitness.timeOnFeet needs the scheduled scored steps');
  }

  /** endsOffFeet: the first box but the start-feet to touch the ground (the lowest index on that step), which ends the evaluation; else -1. */
  get leftFeetOn(): number {
    return this.offFeetBox;
  }

  /** timeOnFeet: the share of the scheduled scored steps that came before it left its feet, what its score is multiplied by; 1 while it has not, or without the rule. */
  get onFeetShare(): number {
    return this.params.timeOnFeet && this.offFeetBox >= 0 ? Math.min(1, this.steps / (this.scheduledSteps as number)) : 1;
  }

  /** The scored steps so far. */
  get scoredSteps(): number {
    return this.steps;
  }

  /** The start-feet ('start-feet', 'one-foot', 'alternate'), lowest first, once primed; else [-1, -1]. */
  get startFeet(): readonly [number, number] {
    return this.feet;
  }

  /** z0, the head's height when scoring started. */
  get headStart(): number {
    return this.z0;
  }

  /** The state at the end of the settle: z0 and P0 are read here. */
  prime(f: Frame): void {
    this.z0 = f.head[1];
    this.p0x = this.px = f.head[0];
    this.py = f.head[1];
    this.p0z = this.pz = f.head[2];
    this.prevLin.set(Array.from({ length: this.limbs.length * 3 }, (_, i) => f.linvel[i]));
    this.prevAng.set(Array.from({ length: this.limbs.length * 3 }, (_, i) => f.angvel[i]));
    if (this.namesFeet) this.feet = this.lowestLimbs(f);
    this.primed = true;
  }

  /** The two LIMB boxes whose lowest points are lowest (ties to the lower index; -1 for a missing one). */
  private lowestLimbs(f: Frame): [number, number] {
    const b = f.bottom;
    if (!b) throw new Error(`fitness.footing '${this.params.footing}' needs each box's lowest point in the frame`);
    let first = -1, second = -1;
    for (let l = 0; l < this.limbs.length; l++) {
      if (this.limbs[l].type !== 'LIMB') continue;
      if (first < 0 || b[l] < b[first]) {
        second = first;
        first = l;
      } else if (second < 0 || b[l] < b[second]) second = l;
    }
    return [first, second];
  }

  /** One scored step. */
  step(f: Frame): void {
    if (!this.primed) throw new Error('FitnessAccumulator.step before prime');
    const { theta } = this.schedule;
    const authors = this.params.variant === 'authors-code';
    let limbContacts = 0;
    let bodyContact = false;
    let offStartFeet = false;
    let feetDown = 0;
    let footDown = -1;
    for (let l = 0; l < this.limbs.length; l++) {
      const o = l * 3;
      if (f.touching[l]) {
        const limb = this.limbs[l];
        this.touchedEver[l] = true;
        if (limb.type === 'LIMB') limbContacts++;
        else bodyContact = true;
        if (l !== this.feet[0] && l !== this.feet[1]) {
          if (this.params.endsOffFeet && this.offFeetBox < 0) this.offFeetBox = l;
          offStartFeet = true;
        } else {
          feetDown++;
          footDown = l === this.feet[0] ? 0 : 1;
        }
        const v = [f.linvel[o], f.linvel[o + 1], f.linvel[o + 2]];
        const w = [f.angvel[o], f.angvel[o + 1], f.angvel[o + 2]];
        const pv = this.prevLin, pw = this.prevAng;
        let d = 0;
        if (authors && this.params.authorsAngularDamage === 'vertical') {
          for (let k = 0; k < 3; k++) {
            const c = limb.mass * v[k] * pv[o + k];
            if (c < -theta) d += -c / theta;
          }
          // the authors' loop overwrites the other axes: only the vertical spin, with the
          // box's body-frame moment about its own vertical (Rapier y) axis
          const cw = limb.inertia[1] * w[1] * pw[o + 1];
          if (cw < -theta) d += -cw / theta;
        } else if (authors) {
          const J = inertiaDiagonal(f.rotation, l * 4, limb.inertia);
          for (let k = 0; k < 3; k++) {
            const c = limb.mass * v[k] * pv[o + k];
            if (c < -theta) d += -c / theta;
            const cw = J[k] * w[k] * pw[o + k];
            if (cw < -theta) d += -cw / theta;
          }
        } else {
          const I = -limb.mass * (v[0] * pv[o] + v[1] * pv[o + 1] + v[2] * pv[o + 2]);
          const Jw = inertiaTimes(f.rotation, l * 4, limb.inertia, [pw[o], pw[o + 1], pw[o + 2]]);
          const Iw = -(w[0] * Jw[0] + w[1] * Jw[1] + w[2] * Jw[2]);
          if (I > theta) d += I;
          if (Iw > theta) d += Iw;
        }
        this.damageByLimb[l] += d;
      }
      for (let k = 0; k < 3; k++) {
        this.prevLin[o + k] = f.linvel[o + k];
        this.prevAng[o + k] = f.angvel[o + k];
      }
    }
    if (limbContacts <= 2 && !bodyContact) this.twoLimb++;

    const [hx, hy, hz] = f.head;
    const dx = hx - this.px;
    const dz = hz - this.pz;
    const { maxStepMotion } = this.params;
    // [code] a step in which the head jumped a metre or more is not counted (a solver kick, not a walk)
    const jumped = maxStepMotion !== undefined && Math.sqrt(dx * dx + (hy - this.py) * (hy - this.py) + dz * dz) >= maxStepMotion;
    const { footing } = this.params;
    // 'one-foot': a walk's single-support phases; double support and flight do not count
    const offFeet =
      footing !== undefined &&
      (bodyContact ||
        (footing === 'two-limbs' && limbContacts > 2) ||
        (footing === 'start-feet' && offStartFeet) ||
        (this.oneFootAlone && (offStartFeet || feetDown !== 1)));
    const headBelowBox = this.params.headOnTop === true && !this.headIsHighest(f);
    const counted = jumped || offFeet || headBelowBox ? 0 : headThreshold(hy, this.z0, this.params.delta, this.params.strictThreshold);
    // capHeight: raising the head above its starting height earns nothing more
    const t = this.params.capHeight === true ? Math.min(counted, this.z0) : counted;
    this.sx += t * dx;
    this.sz += t * dz;
    this.headBelowSteps = t === 0 ? this.headBelowSteps + 1 : 0;
    if (t !== 0) {
      this.counted++;
      this.cx += dx;
      this.cz += dz;
      if (footing === 'alternate') {
        const b = this.byFoot[footDown];
        b[0] += t * dx;
        b[1] += t * dz;
        b[2] += dx;
        b[3] += dz;
      }
    }
    this.px = hx;
    this.py = hy;
    this.pz = hz;
    this.heightSum += hy;
    this.steps++;
  }

  /** No box's centre is above the head's (the gait rules' "highest box", ties to the head). */
  private headIsHighest(f: Frame): boolean {
    const s = f.state;
    if (!s) throw new Error('fitness.headOnTop needs the state of every box in the frame');
    const head = s[this.headIndex * STATE_STRIDE + 1];
    for (let l = 0; l < this.limbs.length; l++) if (s[l * STATE_STRIDE + 1] > head) return false;
    return true;
  }

  /** Total damage D: head × factor, the most damaged LIMB limbs exempt, scaled. */
  private totalDamage(): { damage: number; exempt: number[] } {
    const order = this.limbs
      .map((l, i) => ({ i, d: this.damageByLimb[i], limb: l.type === 'LIMB' }))
      .filter((x) => x.limb)
      .sort((a, b) => b.d - a.d || a.i - b.i);
    const exempt = order.slice(0, this.params.exemptLimbs).map((x) => x.i);
    let sum = 0;
    this.limbs.forEach((l, i) => {
      if (exempt.includes(i)) return;
      sum += (l.type === 'HEAD' ? this.params.headDamageFactor : 1) * this.damageByLimb[i];
    });
    return { damage: sum * this.params.damageScale, exempt };
  }

  result(): FitnessResult {
    const ex = this.px - this.p0x;
    const ez = this.pz - this.p0z;
    const areaOf = (sx: number, sz: number, cx: number, cz: number): number => {
      if (this.params.variant !== 'authors-code') return ex * sx + ez * sz;
      const n = Math.sqrt(cx * cx + cz * cz);
      return n > 0 ? (sx * cx + sz * cz) / n : 0;
    };
    // 'alternate': both feet must carry the walk, so a vault or a stance on one foot scores 0
    const [a, b] = this.byFoot;
    const area =
      this.params.footing === 'alternate'
        ? 2 * Math.min(areaOf(a[0], a[1], a[2], a[3]), areaOf(b[0], b[1], b[2], b[3]))
        : areaOf(this.sx, this.sz, this.cx, this.cz);
    const { damage, exempt } = this.totalDamage();
    // timeOnFeet: a fall keeps the share of the schedule that came before it
    const fitness = (area / (1 + this.schedule.mu * damage)) * this.onFeetShare;
    const seconds = this.steps * this.dt;
    const distance = Math.sqrt(ex * ex + ez * ez);
    return {
      fitness,
      area,
      damage,
      damageByLimb: [...this.damageByLimb],
      exemptLimbs: exempt,
      z0: this.z0,
      gait: {
        headAboveFraction: this.steps ? this.counted / this.steps : 0,
        limbsTouched: this.touchedEver.filter(Boolean).length,
        twoLimbSupportFraction: this.steps ? this.twoLimb / this.steps : 0,
        headSpeed: seconds > 0 ? distance / seconds : 0,
        distance,
        meanHeadHeightRatio: this.steps && this.z0 > 0 ? this.heightSum / this.steps / this.z0 : 0,
      },
    };
  }
}
