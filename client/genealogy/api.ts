/**
 * The genealogy page's view of the server's JSON API. Every answer is
 * checked against a schema (shared/genealogy-api.ts for the genealogy
 * endpoints, shared/api.ts for the rest), so a server that drifted shows up
 * as a message on the page, not as an empty chart.
 */
import { ApiError, apiRequest } from '../common/api.ts';
import type { z } from 'zod';
import {
  type CreatureSummaryDto,
  type GenerationStatsDto,
  type RunDto,
  creatureListSchema,
  creatureSummarySchema,
  generationStatsListSchema,
  runSchema,
} from '../../shared/api.ts';
import {
  type ContributionsDto,
  type ConvergenceDto,
  type PedigreeGraphDto,
  contributionsSchema,
  convergenceSchema,
  pedigreeGraphSchema,
} from '../../shared/genealogy-api.ts';
import type { Measure } from './route.ts';

export { ApiError };

const request = <T>(schema: z.ZodType<T>, path: string, signal?: AbortSignal): Promise<T> =>
  apiRequest(schema, path, { signal });

export const getCreature = (id: number): Promise<CreatureSummaryDto> => request(creatureSummarySchema, `creatures/${id}`);
export const getRun = (id: number): Promise<RunDto> => request(runSchema, `runs/${id}`);
export const getGenerations = (runId: number): Promise<GenerationStatsDto[]> => request(generationStatsListSchema, `runs/${runId}/generations`);

export const getContributions = (id: number, k: number, measure: Measure, signal?: AbortSignal): Promise<ContributionsDto> =>
  request(contributionsSchema, `creatures/${id}/contributions?generation=${k}&measure=${measure}`, signal);

export const getPedigree = (id: number, depth: number, signal?: AbortSignal): Promise<PedigreeGraphDto> =>
  request(pedigreeGraphSchema, `creatures/${id}/pedigree?depth=${depth}`, signal);

export const getConvergence = (runId: number, measure: Measure, signal?: AbortSignal): Promise<ConvergenceDto> =>
  request(convergenceSchema, `runs/${runId}/convergence?measure=${measure}`, signal);

/** Every creature of one generation (the API pages by 1000). */
export async function getGeneration(runId: number, generation: number, signal?: AbortSignal): Promise<CreatureSummaryDto[]> {
  const out: CreatureSummaryDto[] = [];
  const limit = 1000;
  for (let offset = 0; ; offset += limit) {
    const page = await request(creatureListSchema, `runs/${runId}/creatures?generation=${generation}&sort=index&order=asc&limit=${limit}&offset=${offset}`, signal);
    out.push(...page);
    if (page.length < limit || offset > 100_000) return out;
  }
}

/** The run's best creature over its complete generations (null when it has none yet). */
export function bestOfRun(stats: readonly GenerationStatsDto[]): { id: number; generation: number; fitness: number } | null {
  let best: { id: number; generation: number; fitness: number } | null = null;
  for (const s of stats) {
    if (!s.complete || s.bestCreatureId === null) continue;
    if (best === null || s.best > best.fitness) best = { id: s.bestCreatureId, generation: s.generation, fitness: s.best };
  }
  return best;
}
