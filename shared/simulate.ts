/**
 * One creature in a physics world: build, step, score. The same code runs
 * in a Node worker and in the browser's viewer; the viewer reads poses
 * between steps and never changes the world.
 *
 * Two engines (sim.engine): Rapier, whose world shared/world.ts builds
 * (buildWorld(), addCreature()), and ODE, the authors' engine, in
 * WebAssembly (shared/ode.ts). Simulation steps, guards and scores one
 * creature through the CreaturePhysics seam below, whichever engine it is.
 * A Rapier creature owns a world of its own (what evaluate() and the browser
 * use), or shares one with other creatures, kept apart by collision groups
 * (shared/world-batch.ts, as the Node evaluator runs them); each creature's
 * result is the same bits either way. An ODE creature always has its own.
 *
 * A step: read every body's pose and velocities, check the blow-up guards,
 * score (after the settle), let the kernel run sensors, brain and actuators,
 * set the motors (beforePhysics), step the physics, read the new state
 * (afterPhysics).
 */
import type { Genome } from './genome.ts';
import { type EvaluationParams, type GenerationSchedule, type SimParams, scheduleFor } from './params.ts';
import { type Phenotype, develop } from './develop.ts';
import { type QualityProblem, checkQuality } from './quality.ts';
import { buildBrain } from './brain.ts';
import { type FitnessResult, type Frame, type GaitFigures, type LimbMass, FitnessAccumulator } from './fitness.ts';
import { type Controller, STATE_STRIDE } from './kernel.ts';
import type { Engine } from './engine.ts';
import type { OdeWorld } from './ode.ts';
import { type Box, type Quat, QUAT_IDENTITY, boxPenetrationAt, qconj, qmul, rotate } from './geometry.ts';
import { type RapierWorld, type RevoluteJoint, type RigidBody, addCreature, buildWorld, limbMasses } from './world.ts';

export const FLAGS = ['invalid-body', 'non-finite', 'runaway-speed', 'interpenetration', 'joint-failure', 'evaluation-error', 'fell'] as const;
export type Flag = (typeof FLAGS)[number];

export interface EvaluationResult {
  readonly fitness: number;
  readonly area: number;
  readonly damage: number;
  readonly damageByLimb: readonly number[];
  readonly steps: number;
  readonly simSeconds: number;
  readonly flags: readonly Flag[];
  /** Why a flag was raised, or the quality problems of an invalid body. */
  readonly notes: readonly string[];
  readonly gait: GaitFigures;
  readonly limbs: number;
  readonly schedule: GenerationSchedule;
  /** Screening only: the evaluation was cut short because the head stayed below the threshold. */
  readonly earlyStopped: boolean;
}

export interface SimulationOptions {
  /**
   * Screening only: when the head has first stayed below the threshold this
   * long (s), stop if the score so far is below earlyStopMinScore. Off when
   * absent. tests/bench/screening.ts measures how often it is wrong.
   */
  readonly earlyStopBelowSeconds?: number;
  readonly earlyStopMinScore?: number;
}

const EMPTY_GAIT: GaitFigures = Object.freeze({
  headAboveFraction: 0,
  limbsTouched: 0,
  twoLimbSupportFraction: 0,
  headSpeed: 0,
  distance: 0,
  meanHeadHeightRatio: 0,
});

/** How often the interpenetration guard looks (it is the costliest guard). */
const PENETRATION_CHECK_SECONDS = 0.1;

/** The raw-set calls of the step path (rapier.js's RawRigidBodySet and RawImpulseJointSet); each writes into any indexable target. */
interface RawBodySet {
  rbTranslation(handle: number, target: ArrayLike<number>): void;
  rbRotation(handle: number, target: ArrayLike<number>): void;
  rbLinvel(handle: number, target: ArrayLike<number>): void;
  rbAngvel(handle: number, target: ArrayLike<number>): void;
}
interface RawJointSet {
  jointConfigureMotorVelocity(handle: number, axis: number, targetVel: number, factor: number): void;
}

/** Where a Simulation lives when it shares a world: the world, and its colliders' collision groups there. */
export interface SharedPlace {
  readonly world: RapierWorld;
  readonly groups: number;
}

/**
 * A creature's bodies in whichever engine: Simulation reads, drives and
 * steps them through this alone.
 */
interface CreaturePhysics {
  /**
   * Writes the state now into state (STATE_STRIDE numbers per box). When the
   * engine itself says which boxes touch the ground (ODE's contacts) it
   * writes touching too and returns true; false: Simulation decides from
   * each box's lowest point (sim.contactTolerance).
   */
  read(state: Float64Array, touching: Uint8Array): boolean;
  /** Each hinge's motor target, out[i] for box i's hinge (out[0] unused), for the next step. */
  drive(out: Float64Array): void;
  /** One step of the creature's own world (a shared world is stepped by its owner). */
  step(): void;
  /** Warnings the engine has given while stepping this creature (ODE's messages; Rapier gives none). */
  warnings(): number;
  dispose(): void;
}

/** A creature in a Rapier world: straight to rapier.js's raw sets on the step path (the wrappers' scratch copies cost as much as the calls). */
class RapierPhysics implements CreaturePhysics {
  private readonly rawBodies: RawBodySet;
  private readonly rawJoints: RawJointSet;
  private readonly bodyHandles: Float64Array;
  private readonly jointHandles: Float64Array;
  private readonly revoluteAxis: number;
  /** Views of the state, 4 per body (p, q, v, w), that Rapier writes into. */
  private readonly stateViews: Float64Array[] = [];

  constructor(
    private readonly world: RapierWorld,
    /** False when the world is shared: dispose() then disables this creature's bodies instead of freeing the world. */
    private readonly ownsWorld: boolean,
    private readonly bodies: readonly RigidBody[],
    joints: readonly (RevoluteJoint | null)[],
    state: Float64Array,
    private readonly gain: number,
  ) {
    this.rawBodies = (world.bodies as unknown as { raw: RawBodySet }).raw;
    this.rawJoints = (world.impulseJoints as unknown as { raw: RawJointSet }).raw;
    this.bodyHandles = Float64Array.from(bodies, (b) => b.handle);
    this.jointHandles = Float64Array.from(joints, (j) => (j ? j.handle : -1));
    const hinge = joints.find((j) => j !== null);
    this.revoluteAxis = hinge ? (hinge as unknown as { rawAxis(): number }).rawAxis() : 0;
    for (let i = 0; i < bodies.length; i++) {
      const o = i * STATE_STRIDE;
      this.stateViews.push(state.subarray(o, o + 3), state.subarray(o + 3, o + 7), state.subarray(o + 7, o + 10), state.subarray(o + 10, o + 13));
    }
  }

  read(): boolean {
    // Rapier writes each body's f32 pose and velocities, element by element, straight into the state
    const raw = this.rawBodies;
    const views = this.stateViews;
    for (let i = 0; i < this.bodyHandles.length; i++) {
      const h = this.bodyHandles[i];
      raw.rbTranslation(h, views[4 * i]);
      raw.rbRotation(h, views[4 * i + 1]);
      raw.rbLinvel(h, views[4 * i + 2]);
      raw.rbAngvel(h, views[4 * i + 3]);
    }
    return false;
  }

  drive(out: Float64Array): void {
    const raw = this.rawJoints;
    const axis = this.revoluteAxis;
    for (let i = 1; i < this.jointHandles.length; i++) raw.jointConfigureMotorVelocity(this.jointHandles[i], axis, out[i], this.gain);
  }

  step(): void {
    this.world.step();
  }

  warnings(): number {
    return 0;
  }

  dispose(): void {
    if (this.ownsWorld) this.world.free();
    else for (const b of this.bodies) b.setEnabled(false);
  }
}

/** A creature in an ODE world of its own (shared/ode.ts): ODE's own contacts say which boxes touch the ground. */
class OdePhysics implements CreaturePhysics {
  private targets: Float64Array | null = null;

  constructor(
    private readonly world: OdeWorld,
    private readonly dt: number,
  ) {}

  read(state: Float64Array, touching: Uint8Array): boolean {
    this.world.readState(state);
    this.world.readTouching(touching);
    return true;
  }

  drive(out: Float64Array): void {
    this.targets = out;
  }

  step(): void {
    // the motors hold their last targets; before the first drive(), 0 (as built)
    this.world.advance(this.targets ?? new Float64Array(this.world.boxes), this.dt);
  }

  warnings(): number {
    return this.world.warnings();
  }

  dispose(): void {
    this.world.free();
  }
}

export class InvalidBodyError extends Error {
  override name = 'InvalidBodyError';
  constructor(readonly problems: readonly QualityProblem[]) {
    super(`invalid body: ${problems.map((p) => p.message).join('; ')}`);
  }
}

export class Simulation {
  readonly body: Phenotype;
  readonly schedule: GenerationSchedule;
  readonly totalSteps: number;
  readonly settleSteps: number;
  readonly headIndex: number;
  readonly masses: readonly LimbMass[];
  /** Current state, STATE_STRIDE numbers per limb (p xyz, q xyzw, v xyz, w xyz). */
  readonly state: Float64Array;
  /** Whether each limb touches the ground now. */
  readonly touching: Uint8Array;
  stepIndex = 0;
  flags: Flag[] = [];
  notes: string[] = [];

  private readonly physics: CreaturePhysics;
  private readonly controller: Controller;
  private readonly fitness: FitnessAccumulator;
  private readonly penetrationEvery: number;
  private penetrationSteps = 0;
  private jointErrorSteps = 0;
  /** Each limb's initial rotation relative to its parent, conj(q_parent)·q_child. */
  private readonly q0rel: Quat[];
  private readonly linvel: Float64Array;
  private readonly angvel: Float64Array;
  private readonly rotation: Float64Array;
  private readonly head: [number, number, number] = [0, 0, 0];
  /** What the fitness reads each step: these same arrays, always. */
  private readonly frameView: Frame;
  /** Each limb's lowest point now, and its bounding sphere's radius. */
  private readonly bottom: Float64Array;
  private readonly radius: Float64Array;
  private disposed = false;
  private done = false;
  private earlyStopped = false;
  private earlyStopChecked = false;
  private readonly earlyStopSteps: number;
  private readonly earlyStopMinScore: number;

  /**
   * Develops the genome and builds the creature: into a world of its own, or
   * into place.world (a Rapier world shared with other creatures, kept apart
   * by place.groups). Throws InvalidBodyError for a body that fails the
   * quality checks, before anything is built, and an Error when sim.engine is
   * 'ode' and the engine has no ODE module, or a shared place is asked of it.
   */
  constructor(
    engine: Engine,
    readonly genome: Genome,
    readonly params: EvaluationParams,
    options: SimulationOptions = {},
    place?: SharedPlace,
  ) {
    const { sim } = params;
    this.earlyStopSteps = options.earlyStopBelowSeconds === undefined ? Infinity : Math.max(1, Math.round(options.earlyStopBelowSeconds / sim.dt));
    this.earlyStopMinScore = options.earlyStopMinScore ?? Infinity;
    const ode = sim.engine === 'ode';
    if (ode && place) throw new Error('an ODE creature has a world of its own: it cannot share one');
    if (ode && !engine.ode) throw new Error("sim.engine is 'ode' but this engine has no ODE module (build it: npm run build:ode)");
    this.body = develop(genome, engine.kernel);
    const problems = checkQuality(genome, this.body);
    if (problems.length) throw new InvalidBodyError(problems);
    this.schedule = scheduleFor(params.fitness, params.generation);
    this.totalSteps = Math.round(this.schedule.seconds / sim.dt);
    this.settleSteps = Math.min(Math.round(sim.settleSeconds / sim.dt), this.totalSteps);
    this.headIndex = this.body.limbs.findIndex((l) => l.type === 'HEAD');
    this.masses = limbMasses(this.body, sim);
    const n = this.body.limbs.length;
    this.state = new Float64Array(n * STATE_STRIDE);
    this.touching = new Uint8Array(n);
    this.linvel = new Float64Array(n * 3);
    this.angvel = new Float64Array(n * 3);
    this.rotation = new Float64Array(n * 4);
    this.bottom = new Float64Array(n);
    this.radius = Float64Array.from(this.body.limbs, ({ half: h }) => Math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]));
    this.frameView = { touching: this.touching, linvel: this.linvel, angvel: this.angvel, rotation: this.rotation, head: this.head, state: this.state, bottom: this.bottom };
    this.penetrationEvery = Math.max(1, Math.round(PENETRATION_CHECK_SECONDS / sim.dt));
    this.q0rel = this.body.limbs.map((l) => (l.parent < 0 ? QUAT_IDENTITY : qmul(qconj(this.body.limbs[l.parent].rotation), l.rotation)));
    this.fitness = new FitnessAccumulator(this.masses, this.schedule, params.fitness, sim.dt, this.totalSteps - this.settleSteps);

    // The controller first: a brain the kernel rejects must leave nothing behind in a shared world.
    this.controller = engine.kernel.controller(buildBrain(this.body), {
      dt: sim.dt,
      proprioception: sim.proprioception,
      updatesPerStep: sim.brainUpdatesPerStep,
      accelScale: sim.accelScale,
    });
    try {
      if (ode) {
        const boxes = this.body.limbs.map((l, i) => ({ ...l, mass: this.masses[i].mass }));
        this.physics = new OdePhysics(engine.ode!.world(sim, boxes), sim.dt);
      } else {
        const world = place ? place.world : buildWorld(engine.rapier, sim);
        const { bodies, joints } = addCreature(engine.rapier, world, this.body, this.masses, sim, place?.groups);
        this.physics = new RapierPhysics(world, !place, bodies, joints, this.state, sim.motorGain);
      }
    } catch (e) {
      this.controller.dispose();
      throw e;
    }
    this.readState();
  }

  /** The fitness's start-feet (box indices), once scoring has started, under a footing that names them; else [-1, -1]. */
  get startFeet(): readonly [number, number] {
    return this.fitness.startFeet;
  }

  get finished(): boolean {
    return this.done;
  }

  get simSeconds(): number {
    return this.stepIndex * this.params.sim.dt;
  }

  /** Joint angle and motor target of each limb after the last control step. */
  get controlOutput(): Float64Array {
    return this.controller.output;
  }

  private readState(): void {
    const s = this.state;
    const tol = this.params.sim.contactTolerance;
    const limbs = this.body.limbs;
    const engineTouching = this.physics.read(s, this.touching);
    for (let i = 0; i < limbs.length; i++) {
      const o = i * STATE_STRIDE;
      const i3 = i * 3, i4 = i * 4;
      this.linvel[i3] = s[o + 7];
      this.linvel[i3 + 1] = s[o + 8];
      this.linvel[i3 + 2] = s[o + 9];
      this.angvel[i3] = s[o + 10];
      this.angvel[i3 + 1] = s[o + 11];
      this.angvel[i3 + 2] = s[o + 12];
      const qx = s[o + 3], qy = s[o + 4], qz = s[o + 5], qw = s[o + 6];
      this.rotation[i4] = qx;
      this.rotation[i4 + 1] = qy;
      this.rotation[i4 + 2] = qz;
      this.rotation[i4 + 3] = qw;
      // lowest point: centre y minus the box's half extents projected on world y (row y of the rotation)
      const hf = limbs[i].half;
      const r0 = 2 * (qx * qy + qz * qw);
      const r1 = 1 - 2 * (qx * qx + qz * qz);
      const r2 = 2 * (qy * qz - qx * qw);
      const bottom = s[o + 1] - (Math.abs(r0) * hf[0] + Math.abs(r1) * hf[1] + Math.abs(r2) * hf[2]);
      this.bottom[i] = bottom;
      if (!engineTouching) this.touching[i] = bottom <= tol ? 1 : 0;
    }
    const h = this.headIndex * STATE_STRIDE;
    this.head[0] = s[h];
    this.head[1] = s[h + 1];
    this.head[2] = s[h + 2];
  }

  /** Limb i's box in the current pose. */
  box(i: number): Box {
    const s = this.state;
    const o = i * STATE_STRIDE;
    return {
      center: [s[o], s[o + 1], s[o + 2]],
      rotation: [s[o + 3], s[o + 4], s[o + 5], s[o + 6]],
      half: this.body.limbs[i].half,
    };
  }

  private flag(f: Flag, note: string): void {
    if (!this.flags.includes(f)) {
      this.flags.push(f);
      this.notes.push(note);
    }
  }

  /** Blow-up guards on the current state; true when the evaluation must end. */
  private guard(): boolean {
    const s = this.state;
    const { maxLinearSpeed, maxAngularSpeed } = this.params.sim;
    const maxV2 = maxLinearSpeed * maxLinearSpeed;
    const maxW2 = maxAngularSpeed * maxAngularSpeed;
    for (let i = 0; i < this.body.limbs.length; i++) {
      const o = i * STATE_STRIDE;
      for (let k = 0; k < STATE_STRIDE; k++) {
        if (!Number.isFinite(s[o + k])) {
          this.flag('non-finite', `limb ${i} state is not finite at step ${this.stepIndex}`);
          return true;
        }
      }
      const v2 = s[o + 7] * s[o + 7] + s[o + 8] * s[o + 8] + s[o + 9] * s[o + 9];
      const w2 = s[o + 10] * s[o + 10] + s[o + 11] * s[o + 11] + s[o + 12] * s[o + 12];
      if (v2 > maxV2 || w2 > maxW2) {
        this.flag(
          'runaway-speed',
          `limb ${i} reached ${Math.sqrt(v2).toFixed(1)} m/s, ${Math.sqrt(w2).toFixed(1)} rad/s at step ${this.stepIndex}`,
        );
        return true;
      }
    }
    if (this.stepIndex % this.penetrationEvery === 0) {
      const depth = this.maxPenetration();
      if (depth > this.params.sim.maxPenetration) this.penetrationSteps += this.penetrationEvery;
      else this.penetrationSteps = 0;
      if (this.penetrationSteps * this.params.sim.dt >= this.params.sim.maxPenetrationSeconds) {
        this.flag('interpenetration', `penetration of ${depth.toFixed(3)} m lasted ${this.params.sim.maxPenetrationSeconds} s`);
        return true;
      }
      const { maxJointSeparation, maxJointTwist } = this.params.sim;
      const j = maxJointSeparation === undefined && maxJointTwist === undefined ? { separation: 0, twist: 0 } : this.jointError();
      const broken = j.separation > (maxJointSeparation ?? Infinity) || j.twist > (maxJointTwist ?? Infinity);
      this.jointErrorSteps = broken ? this.jointErrorSteps + this.penetrationEvery : 0;
      if (this.jointErrorSteps * this.params.sim.dt >= this.params.sim.maxPenetrationSeconds) {
        this.flag(
          'joint-failure',
          `a hinge came apart (anchors ${j.separation.toFixed(3)} m apart, off-axis sin(θ/2) ${j.twist.toFixed(2)}) for ${this.params.sim.maxPenetrationSeconds} s`,
        );
        return true;
      }
    }
    return false;
  }

  /**
   * The worst hinge error now: how far apart each joint's two anchors are, and
   * how far the child has turned about axes other than its hinge (sine of half
   * that angle). Rapier's joints are soft; a large error is the solver failing,
   * which evolution would otherwise exploit (a catapult).
   */
  jointError(): { separation: number; twist: number } {
    const s = this.state;
    let separation = 0;
    let twist = 0;
    for (const l of this.body.limbs) {
      if (l.parent < 0) continue;
      const o = l.index * STATE_STRIDE;
      const op = l.parent * STATE_STRIDE;
      const qp: Quat = [s[op + 3], s[op + 4], s[op + 5], s[op + 6]];
      const qc: Quat = [s[o + 3], s[o + 4], s[o + 5], s[o + 6]];
      const ap = rotate(qp, l.anchorParent);
      const ac = rotate(qc, l.anchorChild);
      const dx = s[op] + ap[0] - s[o] - ac[0];
      const dy = s[op + 1] + ap[1] - s[o + 1] - ac[1];
      const dz = s[op + 2] + ap[2] - s[o + 2] - ac[2];
      separation = Math.max(separation, Math.sqrt(dx * dx + dy * dy + dz * dz));
      const d = qmul(qconj(this.q0rel[l.index]), qmul(qconj(qp), qc));
      const along = d[0] * l.axis[0] + d[1] * l.axis[1] + d[2] * l.axis[2];
      twist = Math.max(twist, Math.sqrt(Math.max(0, d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - along * along)));
    }
    return { separation, twist };
  }

  /** Deepest penetration between limbs not jointed together, or into the ground. */
  maxPenetration(): number {
    const limbs = this.body.limbs;
    const s = this.state;
    const radius = this.radius;
    let worst = 0;
    for (let i = 0; i < limbs.length; i++) {
      // into the ground: the box's lowest point, as readState() found it (boxBottom()'s arithmetic)
      worst = Math.max(worst, -this.bottom[i]);
      const ri = radius[i];
      const oi = i * STATE_STRIDE;
      for (let j = i + 1; j < limbs.length; j++) {
        if (limbs[j].parent === i || limbs[i].parent === j) continue;
        const rj = radius[j];
        const oj = j * STATE_STRIDE;
        const dx = s[oi] - s[oj], dy = s[oi + 1] - s[oj + 1], dz = s[oi + 2] - s[oj + 2];
        if (dx * dx + dy * dy + dz * dz > (ri + rj) * (ri + rj)) continue;
        worst = Math.max(worst, boxPenetrationAt(s, oi, limbs[i].half, oj, limbs[j].half));
      }
    }
    return worst;
  }

  private frame(): Frame {
    return this.frameView;
  }

  /** Advances one physics step. Returns false once the evaluation is over. */
  step(): boolean {
    if (!this.beforePhysics()) return false;
    this.physics.step();
    this.afterPhysics();
    return true;
  }

  /**
   * The step up to Rapier's: guards, fitness, the kernel, the motors. False
   * when the evaluation is over; the world must then not be stepped for this
   * creature (a shared world disables its bodies, see dispose()). A shared
   * world calls this for each of its creatures, steps once, then calls
   * afterPhysics() for each that returned true.
   */
  beforePhysics(): boolean {
    if (this.done) return false;
    if (this.guard()) {
      this.done = true;
      return false;
    }
    if (this.stepIndex === this.settleSteps) this.fitness.prime(this.frame());
    else if (this.stepIndex > this.settleSteps) this.fitness.step(this.frame());
    if (!this.earlyStopChecked && this.fitness.headBelowSteps >= this.earlyStopSteps) {
      this.earlyStopChecked = true;
      this.earlyStopped = this.fitness.result().fitness < this.earlyStopMinScore;
    }
    const offFeet = this.fitness.leftFeetOn;
    if (this.stepIndex >= this.totalSteps || this.earlyStopped || offFeet >= 0) {
      if (offFeet >= 0) {
        const at = (this.stepIndex * this.params.sim.dt).toFixed(3);
        this.notes.push(`it left its feet at ${at} s: its ${this.body.limbs[offFeet].type} (box ${offFeet}) touched the ground, which ends the evaluation (endsOffFeet)`);
        if (this.params.fitness.timeOnFeet) {
          const share = this.fitness.onFeetShare;
          this.notes.push(`it keeps ${(100 * share).toFixed(1)}% of its score: ${this.fitness.scoredSteps} of its ${this.totalSteps - this.settleSteps} scheduled scored steps came before (timeOnFeet)`);
        }
      }
      if (!this.earlyStopped && this.stepIndex > this.settleSteps) this.checkEnd();
      this.done = true;
      return false;
    }
    this.controller.input.set(this.state);
    this.controller.step();
    this.physics.drive(this.controller.output);
    return true;
  }

  /** After Rapier's step: count it and read the new state. */
  afterPhysics(): void {
    this.stepIndex++;
    this.readState();
  }

  /** The end-of-evaluation rules (mustEndUpright, mustEndOnFeet), at the last step or where endsOffFeet ended it: a creature that breaks one scores 0, flagged 'fell'. */
  private checkEnd(): void {
    const { mustEndUpright, mustEndOnFeet, delta } = this.params.fitness;
    const z0 = this.fitness.headStart;
    const floor = (1 - delta) * z0;
    if (mustEndUpright && this.head[1] < floor) {
      this.flag('fell', `the head ended at ${this.head[1].toFixed(3)} m, below the threshold ${floor.toFixed(3)} m (z0 ${z0.toFixed(3)} m)`);
      return;
    }
    if (mustEndOnFeet) {
      const down = this.body.limbs.flatMap((l, i) => (l.type !== 'LIMB' && this.touching[i] ? [`${l.type} (box ${i})`] : []));
      if (down.length) this.flag('fell', `it ended with its ${down.join(' and ')} on the ground`);
    }
  }

  /** Runs to the end and returns the score. */
  run(): EvaluationResult {
    while (this.step());
    return this.result();
  }

  result(): EvaluationResult {
    const failed = this.flags.length > 0;
    const r: FitnessResult | null = this.stepIndex > this.settleSteps ? this.fitness.result() : null;
    return {
      fitness: failed || !r ? 0 : r.fitness,
      area: failed || !r ? 0 : r.area,
      damage: failed || !r ? 0 : r.damage,
      damageByLimb: r ? r.damageByLimb : this.body.limbs.map(() => 0),
      steps: this.stepIndex,
      simSeconds: this.simSeconds,
      flags: [...this.flags],
      notes: [...this.notes],
      gait: r ? r.gait : EMPTY_GAIT,
      limbs: this.body.limbs.length,
      schedule: this.schedule,
      earlyStopped: this.earlyStopped,
    };
  }

  /** Warnings the engine has given so far for this creature (ODE's messages, e.g. "LCP internal error"; 0 in Rapier). */
  engineWarnings(): number {
    return this.physics.warnings();
  }

  /** Frees the kernel context, and the world if it is this creature's own; in a shared world its bodies are disabled, never removed (removal changes the other creatures' bits). */
  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.controller.dispose();
    this.physics.dispose();
  }
}

/** The result of a creature that was never simulated (or whose evaluation failed): score 0, flagged. */
export function unscoredResult(params: EvaluationParams, flag: Flag, notes: readonly string[]): EvaluationResult {
  return {
    fitness: 0,
    area: 0,
    damage: 0,
    damageByLimb: [],
    steps: 0,
    simSeconds: 0,
    flags: [flag],
    notes: [...notes],
    gait: EMPTY_GAIT,
    limbs: 0,
    schedule: scheduleFor(params.fitness, params.generation),
    earlyStopped: false,
  };
}

/** The result of a creature whose Simulation could not be built (what its constructor threw): 'invalid-body' with the quality problems, or 'evaluation-error'. */
export function unsimulatedResult(params: EvaluationParams, e: unknown): EvaluationResult {
  const notes = e instanceof InvalidBodyError ? e.problems.map((p) => `${p.reason}: ${p.message}`) : [String(e)];
  return unscoredResult(params, e instanceof InvalidBodyError ? 'invalid-body' : 'evaluation-error', notes);
}

/** Simulates and scores one genome in a world of its own. Never throws for a bad body or a blow-up: those come back flagged with score 0. */
export function evaluate(engine: Engine, genome: Genome, params: EvaluationParams, options: SimulationOptions = {}): EvaluationResult {
  let sim: Simulation;
  try {
    sim = new Simulation(engine, genome, params, options);
  } catch (e) {
    return unsimulatedResult(params, e);
  }
  try {
    return sim.run();
  } finally {
    sim.dispose();
  }
}
