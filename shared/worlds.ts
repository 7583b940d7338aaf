/**
 * Named worlds: the physical world a run's creatures are born into and
 * scored in, as one block of parameters. A run stores the block written out
 * (its `sim`, `fitness`, `mutation.sizeLimits` and `world`), so changing a
 * world here never changes a stored run.
 *
 * - `metric`: ours since the start: centimetre boxes at density 1000, Rapier's
 *   stiff contacts, F_max 100 with a stiff motor gain, 10 ms steps.
 * - `authors`: the world the paper's constants were tuned in (MODEL.md §1b):
 *   metre-sized light boxes, soft motors with F_max 1000, 1 cm drop, the
 *   authors' scoring rules. Calibrated against ODE (wasm/oracle, docs/RESULTS.md).
 * - `authors-ode`: the same world in ODE itself, the authors' engine, in
 *   WebAssembly (sim.engine 'ode'; npm run build:ode): not calibrated to
 *   ODE but ODE, so evolution cannot exploit a difference between them.
 */
import { type EvaluationParams, type FitnessParams, type SimParams, evaluationParams } from './params.ts';
import { type GenomePriors, DEFAULT_PRIORS } from './random-genome.ts';
import { WORLD_NAMES, type WorldName } from './run-params.ts';

export { WORLD_NAMES, type WorldName };
/** The authors' own step [code]: what the ODE oracle always uses. */
export const AUTHORS_DT = 1 / 1000;
/**
 * The parameters the ODE oracle runs a creature with: the authors' 1 ms step, whatever step
 * Rapier's world uses. (The oracle's contact mu is its own, the authors' 1 N force limit; it
 * does not read sim.friction, Rapier's calibrated coefficient: wasm/oracle/ode-oracle.c.)
 */
export function oracleParams(p: EvaluationParams): EvaluationParams {
  return { ...p, sim: { ...p.sim, dt: AUTHORS_DT } };
}

export interface World {
  readonly description: string;
  readonly priors: GenomePriors;
  /** What the world sets on top of the defaults (the metric world sets nothing). */
  readonly sim: Partial<SimParams>;
  readonly fitness: Partial<FitnessParams>;
}

/** [code] every side 0.2 m + U[0, 1] m; a torso's length and width and a limb's width ×6. */
export const AUTHORS_PRIORS: GenomePriors = Object.freeze<GenomePriors>({
  ...DEFAULT_PRIORS,
  sides: { HEAD: [0.2, 1.2], TORSO: [0.2, 1.2], LIMB: [0.2, 1.2] },
  // x runs along the limb (away from its parent), y is up, z is the width: the ODE frame's y
  stretch: { HEAD: [1, 1, 1], TORSO: [6, 1, 6], LIMB: [1, 1, 6] },
});

/** The authors' physics (MODEL.md §1b) as Rapier's parameters. */
const AUTHORS_SIM: Partial<SimParams> = Object.freeze<Partial<SimParams>>({
  // [code] the authors' 1 ms. 4 ms (--set sim.dt=0.004) keeps 500 random creatures' statistics
  // within the tolerances of 1 ms at a quarter of the cost, but not every simple scene
  // (docs/PERFORMANCE.md, the dt study)
  dt: AUTHORS_DT,
  massLaw: 'authors', // [code] (l + w + h) / 3 kg
  maxMotorForce: 1000, // [code] MAXFORCE × 10 on every actuation step
  // [code, via CFM 0.01] ODE's soft velocity motor acts as a damper of gain 1/CFM
  motorGain: 100,
  dropHeight: 0.01, // [code]
  // [calibrated] ODE's contact mode 0 bounds friction by mu = 1 N a contact point, not by
  // mu × the normal force: on creatures of 10–30 kg that is a slippery floor. Rapier's
  // friction is Coulomb's; 0.02 gives ODE's population of random creatures best (docs/RESULTS.md)
  friction: 0.02,
  // guards scaled to boxes ten times larger [choice]
  contactTolerance: 0.01,
  maxPenetration: 0.25,
  maxJointSeparation: 0.5,
});

/** The authors' scoring rules [code]. */
const AUTHORS_FITNESS: Partial<FitnessParams> = Object.freeze<Partial<FitnessParams>>({ maxStepMotion: 1, strictThreshold: true, authorsAngularDamage: 'vertical' });

export const WORLDS: Readonly<Record<WorldName, World>> = Object.freeze({
  metric: { description: 'centimetre boxes, stiff contacts and motors, F_max 100 (ours)', priors: DEFAULT_PRIORS, sim: {}, fitness: {} },
  authors: {
    description: "the authors' world: metre-sized light boxes, soft motors with F_max 1000 (MODEL.md §1b)",
    priors: AUTHORS_PRIORS,
    sim: AUTHORS_SIM,
    fitness: AUTHORS_FITNESS,
  },
  'authors-ode': {
    description: "the authors' world in ODE itself, their engine (WebAssembly: npm run build:ode), which Rapier's authors' world only imitates",
    priors: AUTHORS_PRIORS,
    // friction, contactTolerance and motorGain are Rapier's and go unread; ODE takes the authors'
    // contacts, CFM, ERP and motor as they are (shared/ode.ts, ODE_WORLD)
    sim: { ...AUTHORS_SIM, engine: 'ode' },
    fitness: AUTHORS_FITNESS,
  },
});

export function worldPriors(name: WorldName): GenomePriors {
  return WORLDS[name].priors;
}

/** Evaluation parameters in a world: the defaults, then the world's settings, then the overrides. */
export function worldEvaluationParams(
  name: WorldName,
  overrides: { sim?: Partial<SimParams>; fitness?: Partial<FitnessParams>; generation?: number } = {},
): EvaluationParams {
  const w = WORLDS[name];
  return evaluationParams({
    sim: { ...w.sim, ...overrides.sim },
    fitness: { ...w.fitness, ...overrides.fitness },
    generation: overrides.generation,
  });
}

export function parseWorldName(value: string | undefined): WorldName {
  const name = value ?? 'metric';
  if (!Object.hasOwn(WORLDS, name)) throw new Error(`unknown world "${name}" (one of ${WORLD_NAMES.join(', ')})`);
  return name as WorldName;
}
