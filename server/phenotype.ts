/**
 * A genome's phenotype written out for another physics engine (the ODE
 * oracle, wasm/oracle, docs/oracle.md): the evaluation parameters, every box
 * with its pose, mass and hinge exactly as shared/develop.ts builds it, and
 * the brain as shared/brain.ts resolves it, so nothing about development or
 * the brain is written twice.
 *
 * Coordinates are Rapier's (and ours): y is up, gravity along −y. Positions
 * are develop's, the creature resting with its lowest point at height 0; the
 * drop height is NOT applied: the consumer lifts every box by `dropHeight`.
 */
import type { Genome, LimbType } from '../shared/genome.ts';
import type { Kernel, BrainSpec } from '../shared/kernel.ts';
import { type EvaluationParams, type GenerationSchedule, scheduleFor } from '../shared/params.ts';
import { develop } from '../shared/develop.ts';
import { checkQuality } from '../shared/quality.ts';
import { buildBrain } from '../shared/brain.ts';
import { limbMasses } from '../shared/world.ts';
import type { OdeBox } from '../shared/ode.ts';

export const PHENOTYPE_FORMAT = 'upright-phenotype/1';

/** A box as the phenotype prints it: what ODE's world is built from (shared/ode.ts), and its type, inertia and parent anchor. */
export interface PhenotypeBox extends OdeBox {
  readonly type: LimbType;
  /** The box's principal moments about its own axes (its mass is under the world's mass law, sim.massLaw). */
  readonly inertia: readonly number[];
  /** Hinge anchor in the parent's frame (anchorChild is in this box's frame). */
  readonly anchorParent: readonly number[];
}

export interface PhenotypeExport {
  readonly format: typeof PHENOTYPE_FORMAT;
  readonly params: EvaluationParams;
  readonly schedule: GenerationSchedule;
  /** Physics steps of the evaluation, round(schedule.seconds / dt), and of the settle (scoring primes at this step). */
  readonly steps: number;
  readonly settleSteps: number;
  /** The lift the consumer applies to every box (sim.dropHeight, 0 when absent); not in `position`. */
  readonly dropHeight: number;
  readonly up: readonly number[];
  readonly head: number;
  readonly boxes: readonly PhenotypeBox[];
  readonly brain: BrainSpec;
}

export class PhenotypeError extends Error {
  override name = 'PhenotypeError';
}

/** The phenotype of a genome under these parameters; throws PhenotypeError for a body that fails the quality checks. */
export function phenotypeOf(genome: Genome, params: EvaluationParams, kernel: Kernel): PhenotypeExport {
  const body = develop(genome, kernel);
  const problems = checkQuality(genome, body);
  if (problems.length) throw new PhenotypeError(`invalid body: ${problems.map((p) => p.message).join('; ')}`);
  const { sim } = params;
  const schedule = scheduleFor(params.fitness, params.generation);
  // the same step counts as shared/simulate.ts's Simulation
  const steps = Math.round(schedule.seconds / sim.dt);
  const settleSteps = Math.min(Math.round(sim.settleSeconds / sim.dt), steps);
  const masses = limbMasses(body, sim);
  return {
    format: PHENOTYPE_FORMAT,
    params,
    schedule,
    steps,
    settleSteps,
    dropHeight: sim.dropHeight ?? 0,
    up: [0, 1, 0],
    head: body.limbs.findIndex((l) => l.type === 'HEAD'),
    boxes: body.limbs.map((l, i) => ({
      type: l.type,
      size: [...l.size],
      mass: masses[i].mass,
      inertia: [...masses[i].inertia],
      position: [...l.position],
      rotation: [...l.rotation],
      parent: l.parent,
      anchorParent: [...l.anchorParent],
      anchorChild: [...l.anchorChild],
      axis: [...l.axis],
      limits: [...l.limits],
    })),
    brain: buildBrain(body),
  };
}
