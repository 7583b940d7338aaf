/**
 * The dashboard's view of the server's JSON API (docs/api.md). Every answer
 * is checked against the shared/api.ts schemas, so a server that drifted
 * from them shows up as an error on the page, not as a blank chart.
 */
import { ApiError, requestJson } from '../common/api.ts';
import type { z } from 'zod';
import {
  type CreateRunRequest,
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

/** URLs relative to the page, so the dashboard works under a path prefix too. */
export const apiUrl = (path: string) => new URL(`api/${path}`, document.baseURI).href;

const request = <T>(schema: z.ZodType<T>, path: string, init?: RequestInit): Promise<T> =>
  requestJson(schema, apiUrl(path), `${init?.method ?? 'GET'} /api/${path}`, init);

const post = (body?: unknown): RequestInit => ({
  method: 'POST',
  headers: { 'content-type': 'application/json' },
  body: JSON.stringify(body ?? {}),
});

export const listRuns = (): Promise<RunDto[]> => request(runListSchema, 'runs');
export const getRun = (id: number): Promise<RunDto> => request(runSchema, `runs/${id}`);
export const createRun = (r: CreateRunRequest): Promise<RunDto> => request(runSchema, 'runs', post(r));
export const runAction = (id: number, action: 'pause' | 'resume' | 'stop'): Promise<RunDto> => request(runSchema, `runs/${id}/${action}`, post());
export const generations = (id: number): Promise<GenerationStatsDto[]> => request(generationStatsListSchema, `runs/${id}/generations`);
export const topCreatures = (id: number, limit: number, generation?: number): Promise<CreatureSummaryDto[]> =>
  request(creatureListSchema, `runs/${id}/creatures?sort=fitness&order=desc&limit=${limit}${generation === undefined ? '' : `&generation=${generation}`}`);
export const eventsUrl = (id: number) => apiUrl(`runs/${id}/events`);
/** The creature's gait class, from a replay on the server (slow the first time: see gait.ts). */
export const creatureGait = (id: number): Promise<CreatureGaitDto> => request(creatureGaitSchema, `creatures/${id}/gait`);

/** Links the dashboard hands out, relative to the page: the viewer, the genealogy page, the genome download. */
export const viewerHref = (runId: number, creatureId: number) => new URL(`c/${runId}/${creatureId}`, document.baseURI).pathname;
export const genealogyHref = (creatureId: number) => `genealogy.html?creature=${creatureId}`;
export const genomeHref = (creatureId: number) => `api/creatures/${creatureId}/genome`;
