/**
 * One creature in one Rapier world: build, step, score. The same code runs
 * in a Node worker and in the browser's viewer; the viewer reads poses
 * between steps and never changes the world.
 *
 * A step: read every body's pose and velocities, check the blow-up guards,
 * score (after the settle), let the kernel run sensors, brain and actuators,
 * set the motors, step the physics.
 */
import type { Genome } from './genome.ts';
import { type EvaluationParams, type GenerationSchedule, type SimParams, scheduleFor } from './params.ts';
import { type Phenotype, develop, limbBox } from './develop.ts';
import { type QualityProblem, checkQuality } from './quality.ts';
import { buildBrain } from './brain.ts';
import { type FitnessResult, type GaitFigures, type LimbMass, FitnessAccumulator } from './fitness.ts';
import { type Controller, STATE_STRIDE } from './kernel.ts';
import type { Engine, Rapier } from './engine.ts';
import { type Box, type Quat, type Vec3, QUAT_IDENTITY, boxBottom, boxPenetration, qconj, qmul, quatFromTo, rotate } from './geometry.ts';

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

/** A box's mass under the world's mass law (MODEL.md §1b: the authors' (l + w + h) / 3 kg). */
export function boxMass(size: readonly number[], sim: Pick<SimParams, 'density' | 'massLaw'>): number {
  const [x, y, z] = size;
  return sim.massLaw === 'authors' ? (x + y + z) / 3 : sim.density * x * y * z;
}

export function limbMasses(body: Phenotype, sim: Pick<SimParams, 'density' | 'massLaw'>): LimbMass[] {
  return body.limbs.map((l) => {
    const [x, y, z] = l.size;
    const mass = boxMass(l.size, sim);
    return { type: l.type, mass, inertia: [(mass * (y * y + z * z)) / 12, (mass * (x * x + z * z)) / 12, (mass * (x * x + y * y)) / 12] };
  });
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

  private readonly R: Rapier;
  private readonly world: InstanceType<Rapier['World']>;
  private readonly bodies: InstanceType<Rapier['RigidBody']>[] = [];
  private readonly joints: (InstanceType<Rapier['RevoluteImpulseJoint']> | null)[] = [];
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
  private disposed = false;
  private done = false;
  private earlyStopped = false;
  private earlyStopChecked = false;
  private readonly earlyStopSteps: number;
  private readonly earlyStopMinScore: number;

  constructor(
    engine: Engine,
    readonly genome: Genome,
    readonly params: EvaluationParams,
    options: SimulationOptions = {},
  ) {
    const { sim } = params;
    this.earlyStopSteps = options.earlyStopBelowSeconds === undefined ? Infinity : Math.max(1, Math.round(options.earlyStopBelowSeconds / sim.dt));
    this.earlyStopMinScore = options.earlyStopMinScore ?? Infinity;
    this.R = engine.rapier;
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
    this.penetrationEvery = Math.max(1, Math.round(PENETRATION_CHECK_SECONDS / sim.dt));
    this.q0rel = this.body.limbs.map((l) => (l.parent < 0 ? QUAT_IDENTITY : qmul(qconj(this.body.limbs[l.parent].rotation), l.rotation)));
    this.fitness = new FitnessAccumulator(this.masses, this.schedule, params.fitness, sim.dt);

    const R = this.R;
    this.world = new R.World({ x: 0, y: -sim.gravity, z: 0 });
    this.world.timestep = sim.dt;
    this.world.integrationParameters.numSolverIterations = sim.solverIterations;
    if (sim.contactNaturalFrequency !== undefined) this.world.integrationParameters.contact_natural_frequency = sim.contactNaturalFrequency;
    const ground = this.world.createRigidBody(R.RigidBodyDesc.fixed().setTranslation(0, -0.5, 0));
    const groundDesc = R.ColliderDesc.cuboid(1000, 0.5, 1000).setFriction(sim.friction);
    if (sim.restitution !== undefined) groundDesc.setRestitution(sim.restitution);
    this.world.createCollider(groundDesc, ground);

    const lift = sim.dropHeight ?? 0;
    for (const [i, limb] of this.body.limbs.entries()) {
      const [px, py, pz] = limb.position;
      const [qx, qy, qz, qw] = limb.rotation;
      const rb = this.world.createRigidBody(
        R.RigidBodyDesc.dynamic().setTranslation(px, lift ? py + lift : py, pz).setRotation({ x: qx, y: qy, z: qz, w: qw }).setCanSleep(false),
      );
      const desc = R.ColliderDesc.cuboid(limb.half[0], limb.half[1], limb.half[2]).setFriction(sim.friction);
      // a box's inertia follows from its shape and mass either way
      if (sim.massLaw === 'authors') desc.setMass(this.masses[i].mass);
      else desc.setDensity(sim.density);
      if (sim.restitution !== undefined) desc.setRestitution(sim.restitution);
      this.world.createCollider(desc, rb);
      this.bodies.push(rb);
    }
    const v = (a: Vec3) => ({ x: a[0], y: a[1], z: a[2] });
    const q = (a: Quat) => ({ x: a[0], y: a[1], z: a[2], w: a[3] });
    for (const limb of this.body.limbs) {
      if (limb.parent < 0) {
        this.joints.push(null);
        continue;
      }
      const parent = this.body.limbs[limb.parent];
      // Joint frames whose x is the hinge axis and which coincide in the initial pose, so the angle starts at 0.
      const frame2 = quatFromTo([1, 0, 0], limb.axis);
      const rel: Quat = qmul([-parent.rotation[0], -parent.rotation[1], -parent.rotation[2], parent.rotation[3]], limb.rotation);
      const frame1 = qmul(rel, frame2);
      const data = R.JointData.revolute(v(limb.anchorParent), v(limb.anchorChild), { x: 1, y: 0, z: 0 });
      const joint = this.world.createImpulseJoint(data, this.bodies[limb.parent], this.bodies[limb.index], true) as InstanceType<
        Rapier['RevoluteImpulseJoint']
      >;
      joint.setLocalFrame1(v(limb.anchorParent), q(frame1));
      joint.setLocalFrame2(v(limb.anchorChild), q(frame2));
      joint.setContactsEnabled(false);
      joint.setLimits(limb.limits[0], limb.limits[1]);
      joint.configureMotorModel(R.MotorModel.ForceBased);
      joint.setMotorMaxForce(sim.maxMotorForce);
      joint.configureMotorVelocity(0, sim.motorGain);
      this.joints.push(joint);
    }

    this.controller = engine.kernel.controller(buildBrain(this.body), {
      dt: sim.dt,
      proprioception: sim.proprioception,
      updatesPerStep: sim.brainUpdatesPerStep,
      accelScale: sim.accelScale,
    });
    this.readState();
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
    const tv = { x: 0, y: 0, z: 0 };
    const tq = { x: 0, y: 0, z: 0, w: 1 };
    const tol = this.params.sim.contactTolerance;
    for (let i = 0; i < this.bodies.length; i++) {
      const rb = this.bodies[i];
      const o = i * STATE_STRIDE;
      rb.translation(tv);
      const tv_y = tv.y;
      s[o] = tv.x;
      s[o + 1] = tv.y;
      s[o + 2] = tv.z;
      rb.rotation(tq);
      s[o + 3] = tq.x;
      s[o + 4] = tq.y;
      s[o + 5] = tq.z;
      s[o + 6] = tq.w;
      rb.linvel(tv);
      s[o + 7] = this.linvel[i * 3] = tv.x;
      s[o + 8] = this.linvel[i * 3 + 1] = tv.y;
      s[o + 9] = this.linvel[i * 3 + 2] = tv.z;
      rb.angvel(tv);
      s[o + 10] = this.angvel[i * 3] = tv.x;
      s[o + 11] = this.angvel[i * 3 + 1] = tv.y;
      s[o + 12] = this.angvel[i * 3 + 2] = tv.z;
      this.rotation[i * 4] = tq.x;
      this.rotation[i * 4 + 1] = tq.y;
      this.rotation[i * 4 + 2] = tq.z;
      this.rotation[i * 4 + 3] = tq.w;
      // lowest point: centre y minus the box's half extents projected on world y (row y of the rotation)
      const h = this.body.limbs[i].half;
      const r0 = 2 * (tq.x * tq.y + tq.z * tq.w);
      const r1 = 1 - 2 * (tq.x * tq.x + tq.z * tq.z);
      const r2 = 2 * (tq.y * tq.z - tq.x * tq.w);
      const bottom = tv_y - (Math.abs(r0) * h[0] + Math.abs(r1) * h[1] + Math.abs(r2) * h[2]);
      this.touching[i] = bottom <= tol ? 1 : 0;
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
    for (let i = 0; i < this.bodies.length; i++) {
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
    const boxes = limbs.map((_, i) => this.box(i));
    let worst = 0;
    for (let i = 0; i < boxes.length; i++) {
      worst = Math.max(worst, -boxBottom(boxes[i]));
      const hi = limbs[i].half;
      const ri = Math.sqrt(hi[0] * hi[0] + hi[1] * hi[1] + hi[2] * hi[2]);
      for (let j = i + 1; j < boxes.length; j++) {
        if (limbs[j].parent === i || limbs[i].parent === j) continue;
        const hj = limbs[j].half;
        const rj = Math.sqrt(hj[0] * hj[0] + hj[1] * hj[1] + hj[2] * hj[2]);
        const a = boxes[i].center, b = boxes[j].center;
        const dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        if (dx * dx + dy * dy + dz * dz > (ri + rj) * (ri + rj)) continue;
        worst = Math.max(worst, boxPenetration(boxes[i], boxes[j]));
      }
    }
    return worst;
  }

  private frame() {
    return { touching: this.touching, linvel: this.linvel, angvel: this.angvel, rotation: this.rotation, head: this.head };
  }

  /** Advances one physics step. Returns false once the evaluation is over. */
  step(): boolean {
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
    if (this.stepIndex >= this.totalSteps || this.earlyStopped) {
      if (!this.earlyStopped && this.params.fitness.mustEndUpright && this.stepIndex > this.settleSteps) this.checkUpright();
      this.done = true;
      return false;
    }
    this.controller.input.set(this.state);
    this.controller.step();
    const out = this.controller.output;
    const gain = this.params.sim.motorGain;
    for (let i = 1; i < this.joints.length; i++) this.joints[i]!.configureMotorVelocity(out[i], gain);
    this.world.step();
    this.stepIndex++;
    this.readState();
    return true;
  }

  private checkUpright(): void {
    const z0 = this.fitness.headStart;
    const floor = (1 - this.params.fitness.delta) * z0;
    if (this.head[1] < floor) {
      this.flag('fell', `the head ended at ${this.head[1].toFixed(3)} m, below the threshold ${floor.toFixed(3)} m (z0 ${z0.toFixed(3)} m)`);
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

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.controller.dispose();
    this.world.free();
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

/** Simulates and scores one genome. Never throws for a bad body or a blow-up: those come back flagged with score 0. */
export function evaluate(engine: Engine, genome: Genome, params: EvaluationParams, options: SimulationOptions = {}): EvaluationResult {
  let sim: Simulation;
  try {
    sim = new Simulation(engine, genome, params, options);
  } catch (e) {
    const notes = e instanceof InvalidBodyError ? e.problems.map((p) => `${p.reason}: ${p.message}`) : [String(e)];
    return unscoredResult(params, e instanceof InvalidBodyError ? 'invalid-body' : 'evaluation-error', notes);
  }
  try {
    return sim.run();
  } finally {
    sim.dispose();
  }
}
