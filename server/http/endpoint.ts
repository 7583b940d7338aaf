/**
 * An endpoint is declared once, as data: its method, its path, what it takes,
 * and a handler that validates, calls the domain and responds. Each router
 * (routes/*.ts) exports its table; index.ts mounts them, and
 * tests/api-docs.test.ts checks docs/api.md against the same tables.
 */
import type { Request, RequestHandler, Response, Router } from 'express';
import type { Archive } from '../archive.ts';
import type { GaitService } from '../gait-service.ts';
import type { Genealogy } from '../genealogy.ts';
import type { RunManager } from '../runs.ts';
import { HttpError } from './errors.ts';
import { jsonBody, noBody } from './middleware/body.ts';
import { noQuery } from './middleware/no-query.ts';

/** What the handlers work with: the domain. */
export interface ApiContext {
  readonly archive: Archive;
  readonly manager: RunManager;
  readonly genealogy: Genealogy;
  readonly gaits: GaitService;
  /** Interval of the event streams' keep-alive comments (ms). */
  readonly keepAliveMs: number;
}

type Handler = (ctx: ApiContext, req: Request, res: Response) => void | Promise<void>;

export type Endpoint =
  | {
      readonly method: 'GET';
      /** Under /api, in Express's path syntax. */
      readonly path: string;
      /** The handler reads a query string (after the path's id); without this, any query string is a 400 before anything else. */
      readonly takesQuery?: true;
      readonly handle: Handler;
    }
  | {
      /** A state change: guarded (Origin, token), and no query string. */
      readonly method: 'POST';
      readonly path: string;
      /** A JSON object, or nothing (or {}). */
      readonly body: 'json' | 'none';
      readonly handle: Handler;
    };

/** The Allow header of a path: GET brings HEAD. */
const allowOf = (endpoints: readonly Endpoint[]) => endpoints.map((e) => (e.method === 'GET' ? 'GET, HEAD' : e.method)).join(', ');

/** Mounts the endpoints on the router, each path answering 405 with Allow to the methods it does not take. */
export function mount(router: Router, endpoints: readonly Endpoint[], ctx: ApiContext, guard: RequestHandler): void {
  const byPath = new Map<string, Endpoint[]>();
  for (const e of endpoints) byPath.set(e.path, [...(byPath.get(e.path) ?? []), e]);
  for (const [path, list] of byPath) {
    const route = router.route(path);
    for (const e of list) {
      const handle: RequestHandler = (req, res) => e.handle(ctx, req, res);
      if (e.method === 'GET') route.get(...(e.takesQuery ? [] : [noQuery]), handle);
      else route.post(guard, noQuery, ...(e.body === 'json' ? jsonBody : noBody), handle);
    }
    const allow = allowOf(list);
    route.all((req, _res, next) =>
      next(new HttpError(405, `method ${req.method} is not allowed on ${req.baseUrl}${req.path} (allowed: ${allow})`, 'method', { Allow: allow })),
    );
  }
}
