/**
 * The HTTP server: the JSON API (docs/api.md), Server-Sent Events of run
 * progress, and the built client. Every request is validated with the zod
 * schemas of shared/api.ts; a bad one gets a 4xx naming the field, and
 * nothing it does can stop a running evolution.
 */
import express, { type NextFunction, type Request, type RequestHandler, type Response } from 'express';
import { timingSafeEqual } from 'node:crypto';
import { existsSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { createServer as createHttpServer, type Server } from 'node:http';
import { type AddressInfo, isIP } from 'node:net';
import { hostname } from 'node:os';
import { basename, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { z } from 'zod';
import { Archive, type CreatureRecord, type CreatureSummary, type RunRecord, creatureFields } from './archive.ts';
import type { Evaluator } from './evaluator.ts';
import { type FirstStartResult, importGalleryOnFirstStart } from './gallery.ts';
import { GaitBusyError, GaitService, type GaitServiceOptions } from './gait-service.ts';
import { WorkerPool } from './pool.ts';
import { loadNodeKernel } from './node-engine.ts';
import { RunError, RunManager, type RunEvent } from './runs.ts';
import { createRunSchema, creatureQuerySchema, queryNumber } from '../shared/api.ts';
import { evaluationParamsFor, evolutionParamsSchema } from '../shared/evolution.ts';
import { Pedigree, alifeCsv } from '../shared/genealogy.ts';

/** The built client (vite build); UPRIGHT_CLIENT_DIR points elsewhere. */
export const DEFAULT_CLIENT_DIR = process.env.UPRIGHT_CLIENT_DIR || fileURLToPath(new URL('../dist/client', import.meta.url));
/** Addresses that count as this machine only: anything else (even 127.0.0.2) needs the token for state changes. */
const LOOPBACK = new Set(['127.0.0.1', '::1', 'localhost']);
/** Request bodies larger than this are refused with 413. */
export const BODY_LIMIT_BYTES = 16 * 1024;
const SSE_KEEP_ALIVE_MS = 15_000;

export class HttpError extends Error {
  constructor(
    readonly status: number,
    message: string,
    readonly field?: string,
    readonly headers?: Record<string, string>,
  ) {
    super(message);
  }
}

export interface ServerOptions {
  db: string;
  host?: string;
  port?: number;
  workers?: number;
  /** An evaluator to use instead of a worker pool (tests). */
  evaluator?: Evaluator;
  clientDir?: string;
  /** Required for state-changing requests when listening beyond loopback (default: env UPRIGHT_TOKEN). */
  token?: string;
  /**
   * Beyond loopback, the host names (besides IP addresses, this machine's name and the bound
   * name) that requests may carry in Host (default: env UPRIGHT_HOSTS, comma-separated).
   */
  allowedHosts?: readonly string[];
  /** Resume runs left running by a previous server (default true). */
  resume?: boolean;
  /** Runs evolving at once (default 4). */
  maxActiveRuns?: number;
  /** Interval of SSE keep-alive comments (default 15 s). */
  keepAliveMs?: number;
  /**
   * A gallery file to import on the archive's first start (server/gallery.ts;
   * the CLI passes public/gallery.json). Default null: no gallery.
   */
  gallery?: string | null;
  /** Where the server's one-line notices go (default stderr). */
  log?: (line: string) => void;
  /** The gait classes' worker pool and cache (server/gait-service.ts; default: one thread, started on the first request). */
  gait?: GaitServiceOptions;
}

export interface UprightServer {
  readonly url: string;
  readonly manager: RunManager;
  readonly archive: Archive;
  /** What became of the gallery file on this start; null without one. */
  readonly gallery: FirstStartResult | null;
  close(): Promise<void>;
}

/** The first issue as a sentence naming its field: `prefix.path` (query parameters), `path` (body fields), or `root` for the input as a whole. */
function zodMessage(e: z.ZodError, prefix?: string, root?: string): { message: string; field?: string } {
  const i = e.issues[0];
  const path = i.path.map(String);
  if (i.code === 'unrecognized_keys') {
    const keys = i.keys.map((k) => (prefix ? `${prefix}.${k}` : k));
    return { message: `unknown field${keys.length > 1 ? 's' : ''}: ${keys.join(', ')}`, field: keys[0] };
  }
  const field = path.length ? (prefix ? `${prefix}.${path.join('.')}` : path.join('.')) : (prefix ?? root);
  const message = i.message.replace(/^Invalid input: /, '');
  return { message: field ? `${field}: ${message}` : message, field };
}

function parse<T>(schema: z.ZodType<T>, data: unknown, prefix?: string, root?: string): T {
  const r = schema.safeParse(data);
  if (!r.success) {
    const { message, field } = zodMessage(r.error, prefix, root);
    throw new HttpError(400, message, field);
  }
  return r.data;
}

function idParam(req: Request, name: string): number {
  const raw = String(req.params[name]);
  if (!/^[1-9]\d{0,14}$/.test(raw)) throw new HttpError(400, `${name} must be a positive integer, got "${raw.slice(0, 40)}"`, name);
  return Number(raw);
}

const emptyQuery = z.object({}).strict();
const genealogyQuery = z
  .object({
    generation: queryNumber(z.number().int().min(0).max(100_000)).optional(),
    measure: z.enum(['pedigree', 'genetic']).optional(),
    depth: queryNumber(z.number().int().min(0).max(50)).optional(),
  })
  .strict();
const eventsQuery = z.object({ lastEventId: z.string().optional() }).strict();

function tokenMatches(got: string | undefined, token: string): boolean {
  // The scheme is case-insensitive (RFC 9110 §11.1): "bearer" and "BEARER" are "Bearer".
  const m = /^bearer +(.*)$/i.exec(got ?? '');
  if (!m) return false;
  const a = Buffer.from(m[1]);
  const b = Buffer.from(token);
  return a.length === b.length && timingSafeEqual(a, b);
}

/**
 * Which Host headers the server answers (421 otherwise), so that a web page
 * cannot read it through DNS rebinding: the page's requests would carry its own
 * host name. Loopback servers answer to loopback names and their own address.
 * Beyond loopback also to any IP address (a page served from an address cannot
 * be rebound), this machine's name, the bound name, and the names allowed
 * explicitly (UPRIGHT_HOSTS); a name under which other people reach the server
 * (a DNS name, a proxy's) must be listed there.
 */
export function hostPolicy(bound: string, extra: readonly string[] = []): { test(hostHeader: string): boolean; names: string } {
  const loopback = bound === 'localhost' || bound === '::1' || /^127\.\d+\.\d+\.\d+$/.test(bound);
  const names = new Set(['localhost', '127.0.0.1', '[::1]', bound.includes(':') ? `[${bound}]` : bound]);
  if (!loopback) {
    names.delete('0.0.0.0');
    names.delete('[::]');
    for (const n of [hostname(), ...extra]) if (n.trim()) names.add(n.trim().toLowerCase());
  }
  const list = [...names].join(', ') + (loopback ? '' : ' and IP addresses (more names: UPRIGHT_HOSTS)');
  return {
    names: list,
    test(hostHeader: string) {
      const name = hostHeader.replace(/:\d+$/, '').toLowerCase();
      if (names.has(name)) return true;
      return !loopback && (isIP(name) === 4 || (name.startsWith('[') && name.endsWith(']') && isIP(name.slice(1, -1)) === 6));
    },
  };
}

/** The run as the API shows it: the archive's record, and whether (and how far) it is evolving here. */
function runDto(manager: RunManager, archive: Archive, r: RunRecord) {
  return { ...r, generationsDone: archive.completeGenerations(r.id), active: manager.isActive(r.id), progress: manager.progressOf(r.id) };
}

/** The creature as the API shows it, with what the viewer needs to replay it exactly. */
function creatureSummaryDto(c: CreatureSummary) {
  return { id: c.id, runId: c.runId, ...creatureFields(c), parentA: c.parentA, parentB: c.parentB };
}

function creatureDto(run: RunRecord, c: CreatureRecord) {
  const params = evolutionParamsSchema.parse(run.params);
  return { ...creatureSummaryDto(c), genome: c.genome, evaluation: evaluationParamsFor(params, c.generation) };
}

export async function createServer(o: ServerOptions): Promise<UprightServer> {
  const host = o.host ?? '127.0.0.1';
  const token = o.token ?? process.env.UPRIGHT_TOKEN ?? '';
  const needsToken = !LOOPBACK.has(host);
  if (needsToken && !token) {
    throw new Error(`listening on ${host} beyond loopback needs a token: set UPRIGHT_TOKEN`);
  }
  const clientDir = o.clientDir ?? DEFAULT_CLIENT_DIR;
  const archive = Archive.open(o.db);
  let evaluator: Evaluator | undefined;
  try {
    // before anything can list the runs; a bad gallery file is reported, never fatal
    const gallery = o.gallery ? importGalleryOnFirstStart(archive, o.gallery) : null;
    if (gallery && gallery.action !== 'already') (o.log ?? ((l) => process.stderr.write(`${l}\n`)))(`upright: ${gallery.message}`);
    const kernel = await loadNodeKernel();
    evaluator = o.evaluator ?? (await WorkerPool.create(o.workers === undefined ? {} : { workers: o.workers }));
    const manager = new RunManager(archive, evaluator, kernel, { maxActive: o.maxActiveRuns ?? 4 });
    return await listen(o, host, token, needsToken, clientDir, archive, evaluator, manager, gallery);
  } catch (e) {
    if (evaluator && !o.evaluator) await evaluator.close();
    archive.close();
    throw e;
  }
}

async function listen(
  o: ServerOptions,
  host: string,
  token: string,
  needsToken: boolean,
  clientDir: string,
  archive: Archive,
  evaluator: Evaluator,
  manager: RunManager,
  gallery: FirstStartResult | null,
): Promise<UprightServer> {
  const keepAliveMs = o.keepAliveMs ?? SSE_KEEP_ALIVE_MS;
  const hostAllowed = hostPolicy(host, o.allowedHosts ?? (process.env.UPRIGHT_HOSTS ?? '').split(','));

  const app = express();
  app.disable('x-powered-by');
  app.set('etag', false);
  app.set('query parser', 'simple');

  app.use((req, res, next) => {
    res.setHeader('X-Content-Type-Options', 'nosniff');
    res.setHeader('X-Frame-Options', 'DENY');
    res.setHeader('Referrer-Policy', 'no-referrer');
    res.setHeader('Cross-Origin-Opener-Policy', 'same-origin');
    res.setHeader('Cross-Origin-Resource-Policy', 'same-origin');
    res.setHeader('Permissions-Policy', 'camera=(), microphone=(), geolocation=()');
    res.setHeader(
      'Content-Security-Policy',
      "default-src 'self'; script-src 'self' 'unsafe-inline' 'wasm-unsafe-eval'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; connect-src 'self'; worker-src 'self' blob:; object-src 'none'; base-uri 'self'; form-action 'self'; frame-ancestors 'none'",
    );
    const hostHeader = req.headers.host ?? '';
    if (!hostAllowed.test(hostHeader)) {
      return next(new HttpError(421, `this server answers only to ${hostAllowed.names}, not to Host "${hostHeader.slice(0, 100)}"`, 'Host'));
    }
    next();
  });

  // State changes: never from another site's page, and with the token when the
  // server is reachable beyond this machine.
  const guard: RequestHandler = (req, _res, next) => {
    const origin = req.get('origin');
    if (origin !== undefined) {
      let same = false;
      try {
        same = new URL(origin).host === req.get('host');
      } catch {
        same = false;
      }
      if (!same) return next(new HttpError(403, `cross-origin request refused (Origin ${origin.slice(0, 100)})`, 'Origin'));
    }
    if (needsToken && !tokenMatches(req.get('authorization'), token)) {
      return next(new HttpError(401, 'this request needs the header "Authorization: Bearer <UPRIGHT_TOKEN>"', 'Authorization', { 'WWW-Authenticate': 'Bearer' }));
    }
    next();
  };
  const jsonBody: RequestHandler[] = [
    (req, _res, next) => {
      if (!req.is('application/json')) {
        return next(new HttpError(415, `the request body must be JSON with "Content-Type: application/json" (got ${JSON.stringify(req.get('content-type') ?? 'none')})`, 'Content-Type'));
      }
      // JSON is UTF-8 (RFC 8259 §8.1); another charset would be decoded into a garbled body
      const charset = /;\s*charset\s*=\s*"?([^";\s]*)/i.exec(req.get('content-type') ?? '')?.[1];
      if (charset !== undefined && !/^utf-?8$/i.test(charset)) {
        return next(new HttpError(415, `the request body must be UTF-8 JSON: Content-Type names charset ${JSON.stringify(charset.slice(0, 40))}`, 'Content-Type'));
      }
      next();
    },
    express.json({ limit: BODY_LIMIT_BYTES, strict: true }),
  ];
  /** Bodies of the action endpoints: none, or an empty JSON object. */
  const noBody: RequestHandler[] = [
    express.json({ limit: BODY_LIMIT_BYTES, strict: true }),
    (req, _res, next) => {
      const b = req.body as unknown;
      if (b !== undefined && !(typeof b === 'object' && b !== null && !Array.isArray(b) && Object.keys(b).length === 0)) {
        return next(new HttpError(400, 'this endpoint takes no request body (or {})', 'body'));
      }
      next();
    },
  ];
  const noQuery: RequestHandler = (req, _res, next) => {
    parse(emptyQuery, req.query, 'query');
    next();
  };
  const methodNotAllowed =
    (allow: string): RequestHandler =>
    (req, _res, next) =>
      next(new HttpError(405, `method ${req.method} is not allowed on ${req.baseUrl}${req.path} (allowed: ${allow})`, 'method', { Allow: allow }));

  const run = (req: Request) => {
    const id = idParam(req, 'id');
    const r = archive.getRun(id);
    if (!r) throw new HttpError(404, `no run with id ${id}`, 'id');
    return r;
  };
  const creature = (req: Request) => {
    const id = idParam(req, 'id');
    const c = archive.getCreature(id);
    if (!c) throw new HttpError(404, `no creature with id ${id}`, 'id');
    return c;
  };

  const api = express.Router();
  api.use((_req, res, next) => {
    res.setHeader('Cache-Control', 'no-store');
    next();
  });
  api.route('/health').get(noQuery, (_req, res) => {
    res.json({ ok: true });
  }).all(methodNotAllowed('GET, HEAD'));

  api
    .route('/runs')
    .get(noQuery, (_req, res) => {
      res.json(archive.listRuns().map((r) => runDto(manager, archive, r)));
    })
    .post(guard, noQuery, ...jsonBody, (req, res) => {
      const body = parse(createRunSchema, req.body, undefined, 'body');
      const created = manager.create(body);
      res.status(201).location(`/api/runs/${created.id}`).json(runDto(manager, archive, created));
    })
    .all(methodNotAllowed('GET, HEAD, POST'));

  api
    .route('/runs/:id')
    .get(noQuery, (req, res) => {
      res.json(runDto(manager, archive, run(req)));
    })
    .all(methodNotAllowed('GET, HEAD'));

  for (const action of ['pause', 'resume', 'stop'] as const) {
    api
      .route(`/runs/:id/${action}`)
      .post(guard, noQuery, ...noBody, async (req, res) => {
        const r = run(req);
        const after = await manager[action](r.id);
        res.json(runDto(manager, archive, after));
      })
      .all(methodNotAllowed('POST'));
  }

  api
    .route('/runs/:id/generations')
    .get(noQuery, (req, res) => {
      const r = run(req);
      res.json(archive.generationStats(r.id).map(({ runId: _r, updatedAt: _u, ...s }) => s));
    })
    .all(methodNotAllowed('GET, HEAD'));

  api
    .route('/runs/:id/creatures')
    .get((req, res) => {
      const r = run(req);
      const q = parse(creatureQuerySchema, req.query, 'query');
      res.json(archive.queryCreatureSummaries(r.id, { ...q, limit: q.limit ?? 100 }).map((c) => creatureSummaryDto(c)));
    })
    .all(methodNotAllowed('GET, HEAD'));

  api
    .route('/creatures/:id')
    .get(noQuery, (req, res) => {
      const c = creature(req);
      res.json(creatureDto(archive.getRun(c.runId)!, c));
    })
    .all(methodNotAllowed('GET, HEAD'));

  // The gait class needs a replay: computed off the event loop on first request, then cached (server/gait-service.ts).
  const gaits = new GaitService(o.gait);
  api
    .route('/creatures/:id/gait')
    .get(noQuery, async (req, res) => {
      const c = creature(req);
      const params = evaluationParamsFor(evolutionParamsSchema.parse(archive.getRun(c.runId)!.params), c.generation);
      try {
        res.json(await gaits.gaitOf(c, params));
      } catch (e) {
        if (e instanceof GaitBusyError) throw new HttpError(503, e.message, undefined, { 'Retry-After': '2' });
        throw e;
      }
    })
    .all(methodNotAllowed('GET, HEAD'));

  api
    .route('/creatures/:id/genome')
    .get(noQuery, (req, res) => {
      const c = creature(req);
      res.setHeader('Content-Disposition', `attachment; filename="upright-run${c.runId}-creature${c.id}.json"`);
      res.type('application/json').send(JSON.stringify(c.genome, null, 1) + '\n');
    })
    .all(methodNotAllowed('GET, HEAD'));

  // Genealogy (docs/api.md): contributions, pedigree graph, convergence, phylogeny export.
  const pedigreeCache = new Map<number, { count: number; pedigree: Pedigree }>();
  const pedigreeOf = (runId: number) => {
    const count = archive.countCreatures(runId);
    const hit = pedigreeCache.get(runId);
    if (hit && hit.count === count) return hit.pedigree;
    const pedigree = new Pedigree(archive.pedigree(runId));
    pedigreeCache.set(runId, { count: pedigree.size, pedigree });
    if (pedigreeCache.size > 8) pedigreeCache.delete(pedigreeCache.keys().next().value!);
    return pedigree;
  };
  api
    .route('/creatures/:id/contributions')
    .get((req, res) => {
      const c = creature(req);
      const q = parse(genealogyQuery.omit({ depth: true }), req.query, 'query');
      const k = q.generation ?? 0;
      const measure = q.measure ?? 'pedigree';
      if (k >= c.generation) {
        const why = c.generation === 0 ? 'a generation-0 creature has no ancestors' : `must be below the creature's generation ${c.generation}`;
        throw new HttpError(400, `query.generation: ${why}, got ${k}`, 'query.generation');
      }
      const contributions = pedigreeOf(c.runId).contributions(c.id, k, measure);
      const fitness = new Map(archive.creaturesOf(c.runId, k).map((a) => [a.id, a.fitness]));
      const ancestors = [...contributions.entries()]
        .map(([id, contribution]) => ({ id, contribution, fitness: fitness.get(id) ?? archive.getCreature(id)?.fitness ?? null }))
        .sort((a, b) => b.contribution - a.contribution || a.id - b.id);
      res.json({ creature: c.id, runId: c.runId, creatureGeneration: c.generation, generation: k, measure, ancestors });
    })
    .all(methodNotAllowed('GET, HEAD'));
  api
    .route('/creatures/:id/pedigree')
    .get((req, res) => {
      const c = creature(req);
      const q = parse(genealogyQuery.pick({ depth: true }), req.query, 'query');
      res.json({ creature: c.id, runId: c.runId, depth: q.depth ?? 4, ...pedigreeOf(c.runId).graph(c.id, q.depth ?? 4) });
    })
    .all(methodNotAllowed('GET, HEAD'));
  api
    .route('/runs/:id/convergence')
    .get((req, res) => {
      const r = run(req);
      const q = parse(genealogyQuery.pick({ measure: true }), req.query, 'query');
      const best = new Map<number, number>();
      for (const s of archive.generationStats(r.id)) if (s.complete && s.bestCreatureId !== null) best.set(s.generation, s.bestCreatureId);
      res.json({ runId: r.id, ...pedigreeOf(r.id).convergence(best, q.measure ?? 'pedigree') });
    })
    .all(methodNotAllowed('GET, HEAD'));
  api
    .route('/runs/:id/phylogeny')
    .get(noQuery, (req, res) => {
      const r = run(req);
      res.setHeader('Content-Disposition', `attachment; filename="upright-run${r.id}-phylogeny.csv"`);
      res.type('text/csv').send(alifeCsv(archive.pedigree(r.id)));
    })
    .all(methodNotAllowed('GET, HEAD'));

  api
    .route('/runs/:id/events')
    .get((req, res) => {
      const r = run(req);
      const q = parse(eventsQuery, req.query, 'query');
      const header = req.get('last-event-id');
      const raw = header ?? q.lastEventId;
      let after = 0;
      if (raw !== undefined && raw !== '') {
        if (!/^\d{1,16}$/.test(raw.trim())) {
          const field = header !== undefined ? 'Last-Event-ID' : 'query.lastEventId';
          throw new HttpError(400, `${field} must be an event id (a whole number), got "${raw.slice(0, 40)}"`, field);
        }
        after = Number(raw.trim());
      }
      req.socket.setTimeout(0);
      req.socket.setNoDelay(true);
      res.writeHead(200, {
        'Content-Type': 'text/event-stream; charset=utf-8',
        'Cache-Control': 'no-store, no-transform',
        Connection: 'keep-alive',
        'X-Accel-Buffering': 'no',
      });
      const send = (e: RunEvent) => res.write(`id: ${e.id}\nevent: ${e.event}\ndata: ${JSON.stringify(e.data)}\n\n`);
      const { events, missed } = manager.eventsSince(r.id, after);
      // a snapshot first (without an id, so it does not move the client's Last-Event-ID): a client can always resync from it
      const now = archive.getRun(r.id)!;
      const snapshot = {
        runId: r.id,
        status: now.status,
        generation: now.generation,
        active: manager.isActive(r.id),
        progress: manager.progressOf(r.id),
        lastEventId: manager.lastEventId,
        missed,
      };
      res.write(`retry: 2000\nevent: snapshot\ndata: ${JSON.stringify(snapshot)}\n\n`);
      for (const e of events) send(e);
      const unsubscribe = manager.subscribe((e) => {
        if (e.runId === r.id) send(e);
      });
      const keepAlive = setInterval(() => res.write(`: keep-alive\n\n`), keepAliveMs);
      const end = () => {
        clearInterval(keepAlive);
        unsubscribe();
      };
      req.on('close', end);
      res.on('error', end);
    })
    .all(methodNotAllowed('GET, HEAD'));

  api.use((req, _res, next) => {
    next(new HttpError(404, `no such endpoint: ${req.method} /api${req.path.slice(0, 200)}`));
  });
  app.use('/api', api);

  // The client: built files, with /c/RUN/CREATURE served by the viewer page.
  const hasClient = existsSync(join(clientDir, 'index.html'));
  if (hasClient) {
    const viewer = join(clientDir, 'viewer.html');
    // The viewer's asset URLs are relative ('./assets/…'): a <base> back to the
    // app root, relative so that a path prefix still works, makes them resolve
    // from /c/RUN/CREATURE, for the browser's preload scanner too.
    // A malformed address (/c/abc/def) gets the viewer too, with 404: the page says what is wrong with it.
    app.get('/c/:run/:creature', async (req, res, next) => {
      const wellFormed = /^\d{1,15}$/.test(String(req.params.run)) && /^\d{1,15}$/.test(String(req.params.creature));
      let html: string;
      try {
        html = await readFile(viewer, 'utf8');
      } catch {
        return next(new HttpError(404, 'the viewer is not built'));
      }
      const up = req.path.endsWith('/') ? '../../../' : '../../';
      res.setHeader('Cache-Control', 'no-cache');
      res.status(wellFormed ? 200 : 404).type('html').send(html.replace(/<head(\s[^>]*)?>/i, (m) => `${m}\n    <base href="${up}" />`));
    });
    app.use(
      express.static(clientDir, {
        index: 'index.html',
        dotfiles: 'ignore',
        redirect: false,
        setHeaders: (res, path) => {
          // hashed bundles never change; pages are checked each time
          if (/[\\/]assets[\\/]/.test(path) && basename(path) !== 'index.html') res.setHeader('Cache-Control', 'public, max-age=31536000, immutable');
          else res.setHeader('Cache-Control', 'no-cache');
        },
      }),
    );
  } else {
    app.get('/', (_req, res) => {
      res.type('text/plain').send(`The client is not built: run "npm run build" (looked in ${clientDir}). The API is at /api.`);
    });
  }
  // browsers ask for it on every page; without an icon in the client, answer "none" rather than an error
  app.get('/favicon.ico', (_req, res) => {
    res.setHeader('Cache-Control', 'public, max-age=86400');
    res.status(204).end();
  });
  app.use((req, _res, next) => {
    const allowed = req.method === 'GET' || req.method === 'HEAD';
    if (!allowed) return next(new HttpError(405, `method ${req.method} is not allowed on ${req.path.slice(0, 200)}`, 'method', { Allow: 'GET, HEAD' }));
    next(new HttpError(404, `not found: ${req.path.slice(0, 200)}`));
  });

  app.use((err: unknown, req: Request, res: Response, _next: NextFunction) => {
    let status = 500;
    let body: { error: string; field?: string } = { error: 'internal error' };
    const e = err as { status?: number; type?: string; message?: string; expose?: boolean };
    if (err instanceof HttpError) {
      status = err.status;
      body = { error: err.message, ...(err.field ? { field: err.field } : {}) };
      for (const [k, v] of Object.entries(err.headers ?? {})) res.setHeader(k, v);
    } else if (err instanceof RunError) {
      status = err.status;
      body = { error: err.message, ...(err.field ? { field: err.field } : {}) };
    } else if (e?.type === 'entity.parse.failed') {
      status = 400;
      const text = String((err as { body?: unknown }).body ?? '').trim();
      body = /^[[{]/.test(text) || text === ''
        ? { error: `the request body is not valid JSON: ${e.message ?? ''}`.trim(), field: 'body' }
        : { error: `the request body must be a JSON object, got ${JSON.stringify(text.slice(0, 40))}`, field: 'body' };
    } else if (e?.type === 'entity.too.large') {
      status = 413;
      body = { error: `the request body is too large (limit ${BODY_LIMIT_BYTES} bytes)`, field: 'body' };
    } else if (e?.type === 'encoding.unsupported' || e?.type === 'charset.unsupported') {
      status = 415;
      body = { error: e.message ?? 'unsupported encoding', field: 'Content-Encoding' };
    } else if (typeof e?.status === 'number' && e.status >= 400 && e.status < 500) {
      status = e.status;
      body = { error: e.expose !== false && e.message ? e.message : 'bad request' };
    } else {
      console.error(`upright: internal error on ${req.method} ${req.originalUrl.slice(0, 200)}:`, err);
    }
    if (res.headersSent) {
      res.end();
      return;
    }
    res.setHeader('Cache-Control', 'no-store');
    res.status(status).json(body);
  });

  const server: Server = createHttpServer({ maxHeaderSize: 16 * 1024 }, app);
  server.requestTimeout = 60_000;
  server.headersTimeout = 20_000;
  await new Promise<void>((resolve, reject) => {
    server.once('error', reject);
    server.listen(o.port ?? 3000, host, () => {
      server.off('error', reject);
      resolve();
    });
  });
  const addr = server.address() as AddressInfo;
  const url = `http://${addr.family === 'IPv6' ? `[${addr.address}]` : addr.address}:${addr.port}`;
  if (o.resume !== false) manager.resumeInterrupted();

  let closing: Promise<void> | null = null;
  return {
    url,
    manager,
    archive,
    gallery,
    close() {
      closing ??= (async () => {
        await manager.close();
        server.closeAllConnections();
        await new Promise<void>((r) => server.close(() => r()));
        await gaits.close();
        if (!o.evaluator) await evaluator.close();
        archive.close();
      })();
      return closing;
    },
  };
}
