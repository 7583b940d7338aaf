/**
 * Servers for the viewer tests.
 *
 * startArchiveServer: the real server (server/app.ts createServer) on an
 * archive file and a built client, when server/app.ts exists; otherwise a
 * minimal stand-in with the same two routes the viewer uses
 * (/c/:run/:id → viewer.html, GET /api/creatures/:id → CreatureDto) plus the
 * static files, so the viewer can be tested before the server is written.
 *
 * serveDirectory: plain static files from a folder, optionally under a path
 * prefix, no API at all — what a static copy of dist/client gets.
 */
import { existsSync, readFileSync, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join, normalize, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Archive } from '../../server/archive.ts';
import { listenLocal } from './browser.ts';
import { InlineEvaluator } from '../../server/evaluator.ts';
import { evaluationParamsFor, evolutionParamsSchema } from '../../shared/evolution.ts';

export interface RunningServer {
  /** Base URL without a trailing slash. */
  readonly url: string;
  /** Which server this is, for test output. */
  readonly kind: 'server/app.ts' | 'stand-in';
  close(): Promise<void>;
}

const APP = new URL('../../server/app.ts', import.meta.url);

const TYPES: Record<string, string> = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.wasm': 'application/wasm',
  '.json': 'application/json',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
};

type Handler = (path: string) => { status: number; type: string; body: Buffer | string } | null;

function fileIn(dir: string, rel: string): { status: number; type: string; body: Buffer } | null {
  const p = normalize(join(dir, decodeURIComponent(rel)));
  if (p !== dir && !p.startsWith(dir.endsWith(sep) ? dir : dir + sep)) return null;
  if (!existsSync(p) || !statSync(p).isFile()) return null;
  return { status: 200, type: TYPES[extname(p)] ?? 'application/octet-stream', body: readFileSync(p) };
}

async function listen(handler: Handler, kind: RunningServer['kind']): Promise<RunningServer> {
  const server = createServer((req, res) => {
    const path = new URL(req.url ?? '/', 'http://localhost').pathname;
    const r = req.method === 'GET' || req.method === 'HEAD' ? handler(path) : null;
    const out = r ?? { status: 404, type: 'application/json', body: JSON.stringify({ error: `not found: ${path}` }) };
    res.writeHead(out.status, { 'content-type': out.type, 'cache-control': 'no-store' });
    res.end(req.method === 'HEAD' ? undefined : out.body);
  });
  return { ...(await listenLocal(server)), kind };
}

/** Static files of `dir`, reachable under `prefix` (e.g. '/copies/a/'), nothing else. */
export function serveDirectory(dir: string, prefix = '/'): Promise<RunningServer> {
  return listen((path) => (path.startsWith(prefix) ? fileIn(dir, path.slice(prefix.length) || 'index.html') : null), 'stand-in');
}

/** The stand-in: the archive's creatures as server/app.ts shows them, and the client. */
function standIn(db: string, clientDir: string): Promise<RunningServer> {
  const archive = Archive.open(db);
  const json = (status: number, v: unknown) => ({ status, type: 'application/json', body: JSON.stringify(v) });
  return listen((path) => {
    const api = /^\/api\/creatures\/(\d+)$/.exec(path);
    if (api) {
      const c = archive.getCreature(Number(api[1]));
      if (!c) return json(404, { error: `no creature ${api[1]}` });
      const params = evolutionParamsSchema.parse(archive.getRun(c.runId)!.params);
      const { genome, ...rest } = c;
      return json(200, { ...rest, genome, evaluation: evaluationParamsFor(params, c.generation) });
    }
    if (/^\/c\/\d+\/\d+\/?$/.test(path)) return fileIn(clientDir, 'viewer.html');
    return fileIn(clientDir, path.slice(1) || 'index.html');
  }, 'stand-in').then((s) => ({ ...s, close: () => s.close().finally(() => archive.close()) }));
}

/** Which server startArchiveServer starts: server/app.ts when it exists, unless UPRIGHT_VIEWER_STAND_IN=1 asks for the stand-in. */
export function archiveServerKind(): RunningServer['kind'] {
  return existsSync(fileURLToPath(APP)) && process.env.UPRIGHT_VIEWER_STAND_IN !== '1' ? 'server/app.ts' : 'stand-in';
}

export async function startArchiveServer(o: { db: string; clientDir: string }): Promise<RunningServer> {
  if (archiveServerKind() === 'stand-in') return standIn(o.db, o.clientDir);
  // Imported by URL so this file compiles whether or not server/app.ts exists yet.
  const app = (await import(APP.href)) as {
    createServer(x: Record<string, unknown>): Promise<{ url: string; close(): Promise<void> }>;
  };
  const s = await app.createServer({ db: o.db, host: '127.0.0.1', port: 0, clientDir: o.clientDir, evaluator: new InlineEvaluator(), resume: false });
  return { url: s.url, kind: 'server/app.ts', close: () => s.close() };
}
