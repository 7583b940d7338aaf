/** Builds the browser client with Vite when it is missing or older than its sources, so `npm start` needs no separate build step. */
import { copyFileSync, existsSync, readdirSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = fileURLToPath(new URL('..', import.meta.url));
/** ODE's engine, when built (npm run build:ode), goes beside the pages: a static copy of the client then replays ODE creatures too. */
const ODE_ENGINE = 'wasm/ode/build/ode-engine.wasm';
const SOURCES = ['client', 'shared', 'public', 'wasm/kernel.wasm', ODE_ENGINE, 'vite.config.ts'];

function newest(path: string): number {
  if (!existsSync(path)) return 0;
  const s = statSync(path);
  if (!s.isDirectory()) return s.mtimeMs;
  return Math.max(s.mtimeMs, ...readdirSync(path).map((f) => newest(join(path, f))));
}

export async function buildClient(outDir?: string): Promise<void> {
  const { build } = await import('vite');
  const out = outDir ?? join(ROOT, 'dist/client');
  await build({ configFile: join(ROOT, 'vite.config.ts'), logLevel: 'warn', build: { outDir: out, emptyOutDir: true } });
  if (existsSync(join(ROOT, ODE_ENGINE))) copyFileSync(join(ROOT, ODE_ENGINE), join(out, 'ode-engine.wasm'));
}

export async function ensureClientBuilt(clientDir: string): Promise<void> {
  const index = join(clientDir, 'index.html');
  const built = existsSync(index) ? statSync(index).mtimeMs : 0;
  if (built > Math.max(...SOURCES.map((s) => newest(join(ROOT, s))))) return;
  process.stderr.write('upright: building the client (vite build)...\n');
  await buildClient(clientDir);
}
