/**
 * The dashboard's view of the server's JSON API (docs/api.md). Every answer
 * is checked against the shared/api.ts schemas, so a server that drifted
 * from them shows up as an error on the page, not as a blank chart.
 */
import { ApiError, apiRequest as request, apiUrl } from '../common/api.ts';
import {
  type CreateRunRequest,
  type ExtendRunRequest,
  type CreatureGaitDto,
  type CreatureSummaryDto,
  type GenerationStatsDto,
  type RunDto,
  creatureGaitSchema,
  creatureListSchema,
  generationStatsListSchema,
  runListSchema,
  runSchema,
} from '../../shared/api.ts';

export { ApiError };

const post = (body?: unknown): RequestInit => ({
  method: 'POST',
  headers: { 'content-type': 'application/json' },
  body: JSON.stringify(body ?? {}),
});

export const listRuns = (): Promise<RunDto[]> => request(runListSchema, 'runs');
export const getRun = (id: number): Promise<RunDto> => request(runSchema, `runs/${id}`);
export const createRun = (r: CreateRunRequest): Promise<RunDto> => request(runSchema, 'runs', post(r));
export const runAction = (id: number, action: 'pause' | 'resume' | 'stop'): Promise<RunDto> => request(runSchema, `runs/${id}/${action}`, post());
/** Breeds the run on to generation `generations` (POST /api/runs/:id/extend); the answer is the run, running again. */
export const extendRun = (id: number, generations: number): Promise<RunDto> => request(runSchema, `runs/${id}/extend`, post({ generations } satisfies ExtendRunRequest));
export const generations = (id: number): Promise<GenerationStatsDto[]> => request(generationStatsListSchema, `runs/${id}/generations`);
export const topCreatures = (id: number, limit: number, generation?: number): Promise<CreatureSummaryDto[]> =>
  request(creatureListSchema, `runs/${id}/creatures?sort=fitness&order=desc&limit=${limit}${generation === undefined ? '' : `&generation=${generation}`}`);
export const eventsUrl = (id: number) => apiUrl(`runs/${id}/events`);
/** The creature's gait class, from a replay on the server (slow the first time: see gait.ts). */
export const creatureGait = (id: number): Promise<CreatureGaitDto> => request(creatureGaitSchema, `creatures/${id}/gait`);
