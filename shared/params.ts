/**
 * Every number of the creature model (../shared/MODEL.md) as a named, typed,
 * immutable parameter with its default, derived from the table in
 * shared/run-params.ts. A run stores the whole object, so an evaluation can
 * always be replayed exactly.
 */
import { z } from 'zod';
import { FITNESS_PARAMS, SIM_PARAMS, defaultsOf, schemaOf } from './run-params.ts';

export { RAPIER_BUILDS, type RapierBuild, FITNESS_VARIANTS, type FitnessVariant } from './run-params.ts';

/** Physics, sensing and the blow-up guards (shared/run-params.ts has each parameter's bounds, default and source). */
export const simParamsSchema = schemaOf(SIM_PARAMS);
export type SimParams = Readonly<z.infer<typeof simParamsSchema>>;
export const DEFAULT_SIM_PARAMS: SimParams = Object.freeze(defaultsOf(SIM_PARAMS) as SimParams);

/** The fitness and its per-generation schedule (shared/run-params.ts). */
export const fitnessParamsSchema = schemaOf(FITNESS_PARAMS);
export type FitnessParams = Readonly<z.infer<typeof fitnessParamsSchema>>;
export const DEFAULT_FITNESS_PARAMS: FitnessParams = Object.freeze(defaultsOf(FITNESS_PARAMS) as FitnessParams);

/** The footings that name the two start-feet (FitnessAccumulator reads them at prime). */
export const FEET_FOOTINGS: readonly string[] = ['start-feet', 'one-foot', 'alternate'];

/** What is wrong across the fitness parameters, if anything: the one rule one field's bounds cannot say. */
export function fitnessParamsIssue(f: Pick<FitnessParams, 'footing' | 'endsOffFeet' | 'timeOnFeet'>): FitnessParamsIssue | undefined {
  if (f.endsOffFeet && !FEET_FOOTINGS.includes(f.footing ?? '')) {
    return { field: 'endsOffFeet', message: `endsOffFeet needs footing ${FEET_FOOTINGS.map((x) => `'${x}'`).join(', ')} (the start-feet it keeps to), not ${f.footing === undefined ? 'none' : `'${f.footing}'`}` };
  }
  if (f.timeOnFeet && !f.endsOffFeet) return { field: 'timeOnFeet', message: 'timeOnFeet needs endsOffFeet (the moment it leaves its feet is what it weighs)' };
  return undefined;
}

/** One rule across the fitness parameters that is broken: the field it is reported on, and why. */
export interface FitnessParamsIssue {
  readonly field: 'endsOffFeet' | 'timeOnFeet';
  readonly message: string;
}

/** What one evaluation needs besides the genome. */
export const evaluationParamsSchema = z
  .object({
    sim: simParamsSchema,
    fitness: fitnessParamsSchema,
    generation: z.number().int().min(0).max(100000),
  })
  .strict()
  .superRefine((p, ctx) => {
    const issue = fitnessParamsIssue(p.fitness);
    if (issue) ctx.addIssue({ code: 'custom', path: ['fitness', issue.field], message: issue.message });
  });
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
