/** One way for every page to call the JSON API: fetch, read the server's error message, validate the answer. */
import type { z } from 'zod';
import { errorSchema } from '../../shared/api.ts';

/** An API path relative to the page ('api/runs/1'): as an href it works under a path prefix too. */
export const apiPath = (path: string) => `api/${path}`;

/** An API URL resolved against the document base (Node tests pass a base of their own). */
export const apiUrl = (path: string, baseURI: string = document.baseURI) => new URL(apiPath(path), baseURI).href;

/** A request to an API path, its answer validated with schema; named in messages as docs/api.md names it ("GET /api/runs/1"). */
export const apiRequest = <T>(schema: z.ZodType<T>, path: string, init?: RequestInit): Promise<T> =>
  requestJson(schema, apiUrl(path), `${init?.method ?? 'GET'} /api/${path}`, init);

export class ApiError extends Error {
  override name = 'ApiError';
  constructor(
    message: string,
    readonly status: number,
    /** The request field the server named, if any. */
    readonly field?: string,
  ) {
    super(message);
  }
}

/** Fetches url and validates the JSON answer with schema; `label` names the request in messages. */
export async function requestJson<T>(schema: z.ZodType<T>, url: string, label: string, init?: RequestInit): Promise<T> {
  let res: Response;
  try {
    res = await fetch(url, { ...init, headers: { accept: 'application/json', ...init?.headers } });
  } catch (e) {
    if ((e as Error).name === 'AbortError') throw e;
    throw new ApiError(`cannot reach the server: ${(e as Error).message}`, 0);
  }
  let body: unknown;
  try {
    body = await res.json();
  } catch {
    throw new ApiError(`the server answered ${res.status} ${res.statusText} without JSON (${label})`, res.status);
  }
  if (!res.ok) {
    const err = errorSchema.safeParse(body);
    if (err.success) throw new ApiError(err.data.error, res.status, err.data.field);
    throw new ApiError(`the server answered ${res.status} ${res.statusText} (${label})`, res.status);
  }
  const parsed = schema.safeParse(body);
  if (!parsed.success) {
    const i = parsed.error.issues[0];
    throw new ApiError(`unexpected answer from ${label}: ${i.path.join('.') || '(root)'}: ${i.message}`, res.status);
  }
  return parsed.data;
}
