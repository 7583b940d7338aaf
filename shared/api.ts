/**
 * The HTTP API's request and response shapes, shared by the server (which
 * validates requests with them) and the client (which validates responses).
 * docs/api.md describes the endpoints.
 */
import { z } from 'zod';
import { GAIT_CLASSES } from './gait.ts';
import { PRESET_NAMES, evolutionParamsSchema } from './evolution.ts';
import { evaluationParamsSchema } from './params.ts';
import { genomeSchema } from './genome.ts';
import { RUN_STATUSES, SEED_RANGE, WORLD_NAMES, apiShape } from './run-params.ts';

const int = z.number().int();

/** A run may breed at most this many creatures (population × generations). */
export const MAX_RUN_CREATURES = 1_000_000;

/**
 * POST /api/runs: a preset plus flat overrides of its parameters (API_FIELDS
 * in shared/run-params.ts: each field's bounds are its parameter's, tightened
 * where one request could otherwise occupy the machine). Whether the fields
 * fit together (elite < population) is checked on the merged parameters.
 */
export const createRunSchema = z
  .object({
    preset: z.enum(PRESET_NAMES),
    /** The world the preset runs in (shared/worlds.ts); absent: metric. */
    world: z.enum(WORLD_NAMES).optional(),
    seed: int.min(SEED_RANGE.min).max(SEED_RANGE.max).optional(),
    ...apiShape(),
  })
  .strict()
  .superRefine((r, ctx) => {
    if ((r.population ?? 0) * (r.generations ?? 0) > MAX_RUN_CREATURES) {
      ctx.addIssue({ code: 'custom', path: ['generations'], message: 'population × generations must not exceed 1,000,000' });
    }
  });
export type CreateRunRequest = z.infer<typeof createRunSchema>;

/**
 * POST /api/runs/:id/extend: the generation count G to breed the run on to, within the bounds
 * `generations` has on POST /api/runs: an extended run holds what a run created with G would, so
 * the API extends a run only as far as it could have created one. That G is more than the run's
 * own count and that population × G ≤ MAX_RUN_CREATURES are the archive's rules (extendRun).
 */
export const extendRunSchema = z.object({ generations: apiShape().generations.unwrap() }).strict();
export type ExtendRunRequest = z.infer<typeof extendRunSchema>;

/** `progress` events: generation-0 screening (tried/accepted) or a generation's evaluation (evaluated/target), with an ETA for the generation. */
export const progressEventSchema = z.object({
  runId: int,
  phase: z.enum(['screening', 'generation', 'generation-done']),
  generation: int,
  tried: int.optional(),
  accepted: int.optional(),
  evaluated: int.optional(),
  target: int.optional(),
  best: z.number().nullable().optional(),
  mean: z.number().nullable().optional(),
  sd: z.number().optional(),
  etaSeconds: z.number().nullable().optional(),
});
export type ProgressEvent = z.infer<typeof progressEventSchema>;

export { RUN_STATUSES };
export const runStatusSchema = z.enum(RUN_STATUSES);

export const runSchema = z.object({
  id: int,
  preset: z.string(),
  seed: int,
  status: runStatusSchema,
  /** Highest generation with any creature, −1 before the first. */
  generation: int,
  /** Generations complete (of params.generations + 1: generations 0 … G). */
  generationsDone: int.optional(),
  createdAt: z.string(),
  updatedAt: z.string(),
  note: z.string().nullable(),
  params: evolutionParamsSchema,
  /** Evolving in the server right now (GET /api/runs/:id only). */
  active: z.boolean().optional(),
  /** The last progress event of an active run, null when none (GET /api/runs/:id only). */
  progress: progressEventSchema.nullable().optional(),
});
export type RunDto = z.infer<typeof runSchema>;
export const runListSchema = z.array(runSchema);

export const generationStatsSchema = z.object({
  generation: int,
  evaluated: int,
  mean: z.number(),
  sd: z.number(),
  best: z.number(),
  bestCreatureId: int.nullable(),
  beta: z.number().nullable(),
  screeningTries: int.nullable(),
  screeningMean: z.number().nullable(),
  screeningSd: z.number().nullable(),
  complete: z.boolean(),
});
export type GenerationStatsDto = z.infer<typeof generationStatsSchema>;
export const generationStatsListSchema = z.array(generationStatsSchema);

export const gaitSchema = z.object({
  headAboveFraction: z.number(),
  limbsTouched: z.number(),
  twoLimbSupportFraction: z.number(),
  headSpeed: z.number(),
  distance: z.number(),
  meanHeadHeightRatio: z.number(),
});

/** A creature without its genome (list rows). */
export const creatureSummarySchema = z.object({
  id: int,
  runId: int,
  generation: int,
  index: int,
  fitness: z.number(),
  area: z.number(),
  damage: z.number(),
  steps: int,
  simSeconds: z.number(),
  limbs: int,
  gait: gaitSchema,
  flags: z.array(z.string()),
  notes: z.array(z.string()),
  parentA: int.nullable(),
  parentB: int.nullable(),
  operator: z.string(),
  elite: z.boolean(),
  geneShareA: z.number().nullable(),
  tries: int,
});
export type CreatureSummaryDto = z.infer<typeof creatureSummarySchema>;
export const creatureListSchema = z.array(creatureSummarySchema);

/** GET /api/creatures/:id: everything needed to replay it exactly. */
export const creatureSchema = creatureSummarySchema.extend({
  genome: genomeSchema,
  evaluation: evaluationParamsSchema,
});
export type CreatureDto = z.infer<typeof creatureSchema>;

/** The gait class of a creature and its figures (shared/gait.ts GaitSummary). */
export const gaitSummarySchema = z.object({
  class: z.enum(GAIT_CLASSES),
  scoredSteps: int,
  groundedSteps: int,
  headHighest: z.number(),
  headCounted: z.number(),
  airborne: z.number(),
  limbsOnly: z.number(),
  pair: z.array(int),
  carried: z.number(),
  pairBoth: z.number(),
  pairSingle: z.number(),
  bodyDown: z.number(),
  torsoFlips: int,
  distance: z.number(),
  bodyLength: z.number(),
  lastQuarterBelow: z.boolean(),
  endsBelow: z.boolean(),
});
export type GaitSummaryDto = z.infer<typeof gaitSummarySchema>;

/** GET /api/creatures/:id/gait: its class from a replay; gait null (with a note) when it cannot be simulated. */
export const creatureGaitSchema = z.object({
  creature: int,
  gait: gaitSummarySchema.nullable(),
  /** The replayed fitness equals the archived one; null when nothing was replayed. */
  verified: z.boolean().nullable(),
  note: z.string().optional(),
});
export type CreatureGaitDto = z.infer<typeof creatureGaitSchema>;

const NUMERIC = /^[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$/i;
/**
 * A number in a query string: a decimal numeral (not "", "0x10" or "Infinity",
 * which Number() would turn into 0, 16 and ∞); numbers pass through.
 */
export const queryNumber = <T extends z.ZodType<number>>(inner: T) =>
  z.preprocess((v) => (typeof v === 'string' && NUMERIC.test(v) ? Number(v) : v), inner);
const numberParam = z.number().finite().min(-1e300).max(1e300);
/** GET /api/runs/:id/creatures query string. */
export const creatureQuerySchema = z
  .object({
    generation: queryNumber(int.min(0).max(100_000)).optional(),
    minFitness: queryNumber(numberParam).optional(),
    maxFitness: queryNumber(numberParam).optional(),
    sort: z.enum(['fitness', 'index', 'generation']).optional(),
    order: z.enum(['asc', 'desc']).optional(),
    limit: queryNumber(int.min(1).max(1000)).optional(),
    offset: queryNumber(int.min(0).max(10_000_000)).optional(),
  })
  .strict();
export type CreatureQuery = z.infer<typeof creatureQuerySchema>;

/** Every error response. */
export const errorSchema = z.object({ error: z.string(), field: z.string().optional() });
export type ErrorDto = z.infer<typeof errorSchema>;

/**
 * Server-Sent Event names on GET /api/runs/:id/events: `snapshot` (first on
 * every connection, no id), then numbered `status`, `progress` and
 * `generation` events (docs/api.md).
 */
export const SSE_EVENTS = ['status', 'progress', 'generation', 'snapshot'] as const;


/** `status` events: the run's status changed (running, paused, stopped, finished, failed). */
export const statusEventSchema = z.object({
  status: runStatusSchema,
  /** Complete generations, when an evolution ended (finished or paused). */
  generations: int.optional(),
  best: z.object({ id: int, generation: int, fitness: z.number() }).nullable().optional(),
  /** Why it failed. */
  note: z.string().optional(),
});
export type StatusEvent = z.infer<typeof statusEventSchema>;

/** `generation` events: a generation is complete (its statistics are in GET /api/runs/:id/generations). */
export const generationEventSchema = progressEventSchema.extend({
  phase: z.literal('generation-done'),
  best: z.number(),
  mean: z.number(),
  sd: z.number(),
});

/** `snapshot`: sent first on each connection, without an id. */
export const snapshotEventSchema = z.object({
  runId: int,
  status: runStatusSchema,
  generation: int,
  active: z.boolean(),
  progress: progressEventSchema.nullable(),
  /** The id of the last event the server has sent for any run (the stream resumes after the Last-Event-ID given). */
  lastEventId: int,
  /** Events after the Last-Event-ID given were dropped from the server's log: reload the run's state. */
  missed: z.boolean(),
});
export type SnapshotEvent = z.infer<typeof snapshotEventSchema>;
