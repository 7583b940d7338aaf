/**
 * Every number of the creature model (../shared/MODEL.md) as a named, typed,
 * immutable parameter with its default. A run stores the whole object, so an
 * evaluation can always be replayed exactly.
 *
 * Tags in comments: [paper] the paper's equations, [code] the authors' source,
 * [choice] ours (see docs/PERFORMANCE.md for the measurements behind them).
 */
import { z } from 'zod';

export const RAPIER_BUILDS = ['compat', 'simd-compat', 'deterministic-compat'] as const;
export type RapierBuild = (typeof RAPIER_BUILDS)[number];

const finite = z.number().finite();
const positive = finite.positive();

export const simParamsSchema = z
  .object({
    /** Which Rapier WASM package simulates (identical in Node and the browser). */
    rapierBuild: z.enum(RAPIER_BUILDS),
    /** Physics timestep in seconds [choice: stability test, docs/PERFORMANCE.md]. */
    dt: positive.max(0.05),
    /** Rapier solver iterations per step (Rapier's default is 4). */
    solverIterations: z.number().int().min(1).max(32),
    gravity: positive.max(100), // 9.8 [code]
    friction: finite.min(0).max(10), // 1.0 [code]
    /** Restitution of every collider; absent: Rapier's default, 0 (inelastic contacts). */
    restitution: finite.min(0).max(1).optional(),
    /** Box density, kg/m^3 [choice]. */
    density: positive.max(1e5),
    /** Maximum hinge motor torque, N·m (100 [code]; the paper raised it). */
    maxMotorForce: positive.max(1e6),
    /** Gain of Rapier's velocity motor: torque = gain · (target − ω), capped at maxMotorForce [choice]. */
    motorGain: positive.max(1e7),
    /** Network updates per physics step [paper]. */
    brainUpdatesPerStep: z.number().int().min(1).max(20),
    /** Accelerometers are squashed as tanh(a / accelScale) [code]. */
    accelScale: positive,
    /** Feed each joint's angle to the network [code]. */
    proprioception: z.boolean(),
    /** Seconds simulated before scoring starts [code: 100 steps of 1 ms]. */
    settleSeconds: finite.min(0).max(5),
    /** A limb whose lowest point is within this height counts as touching the ground (m) [choice]. */
    contactTolerance: finite.min(0).max(0.1),
    /** Blow-up guards: a body faster than these ends the evaluation with a flag [choice]. */
    maxLinearSpeed: positive,
    maxAngularSpeed: positive,
    /** Penetration deeper than this (m), between limbs or into the ground... */
    maxPenetration: positive,
    /** ...for longer than this (s) ends the evaluation with a flag [choice]. */
    maxPenetrationSeconds: positive,
    /**
     * A hinge that comes apart (anchors further apart than this, m) or bends off its axis
     * (sine of half the off-axis angle above this) for longer than maxPenetrationSeconds is a
     * solver failure: the evaluation ends flagged [choice, docs/PERFORMANCE.md]. Optional so
     * that runs archived before this guard existed (without these fields) replay exactly.
     */
    maxJointSeparation: positive.optional(),
    maxJointTwist: positive.max(1).optional(),
    /**
     * How a box's mass is set. 'density': density × volume (absent means this).
     * 'authors': (l + w + h) / 3 kg whatever its volume, as the authors' code (MODEL.md §1b).
     */
    massLaw: z.enum(['density', 'authors']).optional(),
    /** Rapier's contact natural frequency (Hz): lower is softer. Absent: Rapier's default (30 Hz). */
    contactNaturalFrequency: positive.max(1e4).optional(),
    /** The creature starts with its lowest point this high above the ground (m) [code: 0.01]. Absent: 0. */
    dropHeight: finite.min(0).max(1).optional(),
  })
  .strict();
export type SimParams = Readonly<z.infer<typeof simParamsSchema>>;

export const DEFAULT_SIM_PARAMS: SimParams = Object.freeze({
  rapierBuild: 'simd-compat',
  dt: 1 / 100,
  solverIterations: 4,
  gravity: 9.8,
  friction: 1.0,
  density: 1000,
  maxMotorForce: 100,
  motorGain: 1000,
  brainUpdatesPerStep: 6,
  accelScale: 5,
  proprioception: true,
  settleSeconds: 0.1,
  contactTolerance: 0.005,
  maxLinearSpeed: 50,
  maxAngularSpeed: 200,
  maxPenetration: 0.05,
  maxPenetrationSeconds: 0.25,
  maxJointSeparation: 0.1,
  maxJointTwist: 0.5,
} satisfies SimParams);

export const FITNESS_VARIANTS = ['paper', 'authors-code'] as const;
export type FitnessVariant = (typeof FITNESS_VARIANTS)[number];

export const fitnessParamsSchema = z
  .object({
    variant: z.enum(FITNESS_VARIANTS),
    /** Head-height threshold T(z): counted while z ≥ (1 − δ)·z0 [paper]. */
    delta: finite.min(0).max(1),
    /** Evaluation length T_g = baseSeconds + perGenerationSeconds · g [paper + code]. */
    baseSeconds: positive.max(600),
    perGenerationSeconds: finite.min(0).max(60),
    /** θ_g = theta0 · (1 − g/G)² + thetaFloor [paper; numbers code]. */
    theta0: finite.min(0),
    thetaFloor: finite.min(0),
    /** Planned generations G of the schedule (100 by default). */
    plannedGenerations: z.number().int().min(1).max(100000),
    /** μ_g = mu0 + muPerGeneration · g [code]. */
    mu0: finite.min(0),
    muPerGeneration: finite.min(0),
    /** The head's damage counts this many times [paper]. */
    headDamageFactor: finite.min(0),
    /** The most damaged LIMB limbs (the feet) left out of the damage [paper]. */
    exemptLimbs: z.number().int().min(0).max(18),
    /** Total damage scale [code: 1e-4]. */
    damageScale: finite.min(0),
    /**
     * [choice, off in the paper presets] A creature whose head ends the evaluation
     * below the threshold (1 − δ)·z0 (it fell and stayed down) scores 0, flagged
     * `fell`. Leaning over and toppling scores under both printed and authors'
     * fitness (docs/RESULTS.md); this makes falling cost everything.
     */
    mustEndUpright: z.boolean().optional(),
    /**
     * [code] A scored step counts only when the head moved less than this (m) in that step, and
     * its height is strictly above the threshold. Absent: every step counts (the printed rule).
     */
    maxStepMotion: positive.optional(),
    /** [code] The head must be strictly above (1 − δ)·z0 to count. Absent: at or above (the printed ≥). */
    strictThreshold: z.boolean().optional(),
    /**
     * The authors'-code angular damage: 'all-axes' tests every world axis with the world-frame
     * inertia (absent means this: runs stored before it existed); 'vertical' tests only the
     * vertical spin with the box's body-frame I_zz, as the authors' loop leaves it (MODEL.md §5).
     */
    authorsAngularDamage: z.enum(['all-axes', 'vertical']).optional(),
    /**
     * [choice, off in the paper presets; issue 13 item 7] Which ground contacts a scored step
     * allows: 'limbs', none by a TORSO or HEAD box; 'two-limbs', that and at most two LIMB boxes.
     * A step that breaks the rule counts as if the head were below the threshold. Absent: any.
     */
    footing: z.enum(['limbs', 'two-limbs']).optional(),
  })
  .strict();
export type FitnessParams = Readonly<z.infer<typeof fitnessParamsSchema>>;

export const DEFAULT_FITNESS_PARAMS: FitnessParams = Object.freeze({
  variant: 'paper',
  delta: 0.2,
  baseSeconds: 7.5,
  perGenerationSeconds: 0.5,
  theta0: 0.1,
  thetaFloor: 1e-6,
  plannedGenerations: 100,
  mu0: 0.5,
  muPerGeneration: 0.15,
  headDamageFactor: 10,
  exemptLimbs: 2,
  damageScale: 1e-4,
} satisfies FitnessParams);

/** What one evaluation needs besides the genome. */
export const evaluationParamsSchema = z
  .object({
    sim: simParamsSchema,
    fitness: fitnessParamsSchema,
    generation: z.number().int().min(0).max(100000),
  })
  .strict();
export type EvaluationParams = Readonly<{ sim: SimParams; fitness: FitnessParams; generation: number }>;

/** The per-generation quantities every creature of generation g is scored with. */
export interface GenerationSchedule {
  readonly seconds: number;
  readonly theta: number;
  readonly mu: number;
}

export function scheduleFor(f: FitnessParams, generation: number): GenerationSchedule {
  // Past the planned generations θ stays at its floor rather than rising again.
  const r = Math.max(0, 1 - generation / f.plannedGenerations);
  return {
    seconds: f.baseSeconds + f.perGenerationSeconds * generation,
    theta: f.theta0 * r * r + f.thetaFloor,
    mu: f.mu0 + f.muPerGeneration * generation,
  };
}

export function evaluationParams(
  overrides: { sim?: Partial<SimParams>; fitness?: Partial<FitnessParams>; generation?: number } = {},
): EvaluationParams {
  return evaluationParamsSchema.parse({
    sim: { ...DEFAULT_SIM_PARAMS, ...overrides.sim },
    fitness: { ...DEFAULT_FITNESS_PARAMS, ...overrides.fitness },
    generation: overrides.generation ?? 0,
  });
}
