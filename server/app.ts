/**
 * The server: opens the archive, starts the evaluator and the run manager,
 * and serves the HTTP app of server/http/ (the JSON API of docs/api.md,
 * Server-Sent Events of run progress, and the built client). Nothing a
 * request does can stop a running evolution.
 */
import { createServer as createHttpServer, type Server } from 'node:http';
import type { AddressInfo } from 'node:net';
import { fileURLToPath } from 'node:url';
import type { Express } from 'express';
import { Archive } from './archive.ts';
import type { Evaluator } from './evaluator.ts';
import { type FirstStartResult, importGalleryOnFirstStart } from './gallery.ts';
import { GaitService, type GaitServiceOptions } from './gait-service.ts';
import { Genealogy } from './genealogy.ts';
import { buildApp } from './http/index.ts';
import { loadNodeKernel } from './node-engine.ts';
import { WorkerPool } from './pool.ts';
import { RunManager } from './runs.ts';

/** The built client (vite build); UPRIGHT_CLIENT_DIR points elsewhere. */
export const DEFAULT_CLIENT_DIR = process.env.UPRIGHT_CLIENT_DIR || fileURLToPath(new URL('../dist/client', import.meta.url));
/** Addresses that count as this machine only: anything else (even 127.0.0.2) needs the token for state changes. */
const LOOPBACK = new Set(['127.0.0.1', '::1', 'localhost']);
const SSE_KEEP_ALIVE_MS = 15_000;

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

export async function createServer(o: ServerOptions): Promise<UprightServer> {
  const host = o.host ?? '127.0.0.1';
  const token = o.token ?? process.env.UPRIGHT_TOKEN ?? '';
  const needsToken = !LOOPBACK.has(host);
  if (needsToken && !token) {
    throw new Error(`listening on ${host} beyond loopback needs a token: set UPRIGHT_TOKEN`);
  }
  const archive = Archive.open(o.db);
  let evaluator: Evaluator | undefined;
  try {
    // before anything can list the runs; a bad gallery file is reported, never fatal
    const gallery = o.gallery ? importGalleryOnFirstStart(archive, o.gallery) : null;
    if (gallery && gallery.action !== 'already') (o.log ?? ((l) => process.stderr.write(`${l}\n`)))(`upright: ${gallery.message}`);
    const kernel = await loadNodeKernel();
    evaluator = o.evaluator ?? (await WorkerPool.create(o.workers === undefined ? {} : { workers: o.workers }));
    const manager = new RunManager(archive, evaluator, kernel, { maxActive: o.maxActiveRuns ?? 4 });
    const gaits = new GaitService(o.gait);
    const app = buildApp({
      ctx: { archive, manager, genealogy: new Genealogy(archive), gaits, keepAliveMs: o.keepAliveMs ?? SSE_KEEP_ALIVE_MS },
      host,
      allowedHosts: o.allowedHosts ?? (process.env.UPRIGHT_HOSTS ?? '').split(','),
      token: needsToken ? token : null,
      clientDir: o.clientDir ?? DEFAULT_CLIENT_DIR,
    });
    const { server, url } = await listen({ app, host, port: o.port ?? 3000 });
    if (o.resume !== false) manager.resumeInterrupted();

    const ownEvaluator = o.evaluator ? null : evaluator;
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
          await ownEvaluator?.close();
          archive.close();
        })();
        return closing;
      },
    };
  } catch (e) {
    if (evaluator && !o.evaluator) await evaluator.close();
    archive.close();
    throw e;
  }
}

/** Listens with the limits of docs/api.md (16 KB of headers, 60 s per request); resolves once bound. */
async function listen(o: { app: Express; host: string; port: number }): Promise<{ server: Server; url: string }> {
  const server = createHttpServer({ maxHeaderSize: 16 * 1024 }, o.app);
  server.requestTimeout = 60_000;
  server.headersTimeout = 20_000;
  await new Promise<void>((resolve, reject) => {
    server.once('error', reject);
    server.listen(o.port, o.host, () => {
      server.off('error', reject);
      resolve();
    });
  });
  const addr = server.address() as AddressInfo;
  return { server, url: `http://${addr.family === 'IPv6' ? `[${addr.address}]` : addr.address}:${addr.port}` };
}
