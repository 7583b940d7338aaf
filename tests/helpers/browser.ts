/**
 * Test helpers for running shared/ code in a real headless browser:
 * bundle an entry file with esbuild, serve it from a throwaway local HTTP
 * server, drive a system Chromium with playwright-core. Never downloads a
 * browser: the executable is $CHROMIUM_PATH or /usr/bin/chromium.
 */
import { accessSync, constants } from 'node:fs';
import { type Server, createServer } from 'node:http';
import type { AddressInfo } from 'node:net';
import { build } from 'esbuild';
import { type Browser, type Page, chromium } from 'playwright-core';

/** One ESM bundle (platform browser, target es2022) of entry and everything it imports, as text. */
export async function bundleForBrowser(entry: string): Promise<string> {
  const result = await build({
    entryPoints: [entry],
    bundle: true,
    format: 'esm',
    platform: 'browser',
    target: 'es2022',
    write: false,
    outdir: 'out', // required with write: false only to name the output; nothing is written
    splitting: false,
    sourcemap: false,
    legalComments: 'none',
    logLevel: 'silent',
  });
  const js = result.outputFiles.filter((f) => f.path.endsWith('.js'));
  if (js.length !== 1) throw new Error(`esbuild produced ${js.length} JS outputs for ${entry}, expected 1`);
  return js[0].text;
}

export function chromiumPath(): string {
  return process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';
}

/** Whether the Chromium executable exists and is executable. */
export function chromiumAvailable(): boolean {
  try {
    accessSync(chromiumPath(), constants.X_OK);
    return true;
  } catch {
    return false;
  }
}

export function launchChromium(): Promise<Browser> {
  return chromium.launch({
    executablePath: chromiumPath(),
    args: [
      '--headless',
      '--no-sandbox',
      '--disable-gpu',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--no-first-run',
    ],
  });
}

export interface StaticFile {
  readonly body: string | Uint8Array;
  /** Content-Type, e.g. 'text/javascript' or 'application/wasm'. */
  readonly type: string;
}

export interface LocalServer {
  /** Base URL without a trailing slash, e.g. http://127.0.0.1:41234 */
  readonly url: string;
  close(): Promise<void>;
}

export interface StaticServer extends LocalServer {
  /** Serves one more path from now on. */
  add(path: string, file: StaticFile): void;
}

/** A tiny HTTP server on 127.0.0.1 (random free port) serving exactly these paths, e.g. { '/': ..., '/app.js': ... }. */
export async function serveStatic(files: Record<string, StaticFile>): Promise<StaticServer> {
  const bodies = new Map(Object.entries(files).map(([p, f]) => [p, { type: f.type, body: Buffer.from(f.body) }]));
  const server = createServer((req, res) => {
    const path = new URL(req.url ?? '/', 'http://localhost').pathname;
    const file = bodies.get(path) ?? (path.endsWith('/') ? bodies.get(path + 'index.html') : undefined);
    if (!file || (req.method !== 'GET' && req.method !== 'HEAD')) {
      res.writeHead(file ? 405 : 404, { 'content-type': 'text/plain' }).end(file ? 'method not allowed' : 'not found');
      return;
    }
    res.writeHead(200, { 'content-type': file.type, 'content-length': file.body.length, 'cache-control': 'no-store' });
    res.end(req.method === 'HEAD' ? undefined : file.body);
  });
  const add = (path: string, f: StaticFile) => void bodies.set(path, { type: f.type, body: Buffer.from(f.body) });
  return { ...(await listenLocal(server)), add };
}

/** Starts `server` on 127.0.0.1 at a free port; close() ends it and its open connections. */
export async function listenLocal(server: Server): Promise<LocalServer> {
  await new Promise<void>((resolve, reject) => {
    server.once('error', reject);
    server.listen(0, '127.0.0.1', () => resolve());
  });
  const { port } = server.address() as AddressInfo;
  return {
    url: `http://127.0.0.1:${port}`,
    close: () =>
      new Promise<void>((resolve, reject) => {
        server.close((e) => (e ? reject(e) : resolve()));
        server.closeAllConnections();
      }),
  };
}

/**
 * Collects uncaught page errors and console errors so a test can show them
 * when something in the page goes wrong.
 */
export function collectPageErrors(page: Page): string[] {
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.stack ?? e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console.error: ${m.text()}`);
  });
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()} ${r.failure()?.errorText ?? ''}`));
  return errors;
}

/**
 * The creature pictures of a table (client/dashboard/picture.ts) once all are drawn: for each, its
 * creature id and how many of its pixels are in the head's magenta or the limbs' green.
 */
export async function drawnPictures(page: Page, table: string, timeout = 60_000): Promise<{ creature: number; coloured: number; total: number }[]> {
  const pictures = page.locator(`[data-testid="${table}"] [data-testid="creature-picture"]`);
  await page.waitForFunction(
    (t) => {
      const cs = Array.from(document.querySelectorAll(`[data-testid="${t}"] [data-testid="creature-picture"]`));
      return cs.length > 0 && cs.every((c) => c.getAttribute('data-state') === 'drawn');
    },
    table,
    { timeout, polling: 100 },
  );
  return pictures.evaluateAll((cs) =>
    cs.map((c) => {
      const canvas = c as HTMLCanvasElement;
      const d = canvas.getContext('2d')!.getImageData(0, 0, canvas.width, canvas.height).data;
      let coloured = 0;
      for (let i = 0; i < d.length; i += 4) {
        const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
        if ((r > g + 50 && b > g + 50) || (g > r + 40 && g > b + 40)) coloured++;
      }
      return { creature: Number(canvas.dataset.creature), coloured, total: d.length / 4 };
    }),
  );
}
