/**
 * Building ODE's WebAssembly engine (wasm/ode/build.sh, npm run build:ode):
 * what it needs, and a build on first use that concurrent callers (test
 * files in parallel workers) wait for instead of repeating. The first build
 * fetches Debian's ODE source and compiles it (minutes); later ones relink
 * in seconds.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { BUILT_ODE_ENGINE as ODE_ENGINE_PATH } from './node-engine.ts';

export const ODE_DIR = fileURLToPath(new URL('../wasm/ode/', import.meta.url));
/** The WebAssembly oracle the same script links (tests/ode-engine.test.ts compares the engine with it). */
export const ODE_ORACLE_WASM = join(ODE_DIR, 'build', 'ode-oracle.cjs');
const SOURCES = ['engine.c', 'world.c', 'world.h', 'build.sh', '../oracle/ode-oracle.c', '../oracle/json.c', '../kernel.c'].map((f) => join(ODE_DIR, f));
const LOCK = join(ODE_DIR, 'build', '.building');
/** A first build on a loaded two-core machine took about 10 minutes. */
const LOCK_WAIT_MS = 45 * 60_000;

export class OdeBuildError extends Error {
  override name = 'OdeBuildError';
}

/** Why the engine cannot be built here, or null when it can. */
export function odeBuildUnavailable(): string | null {
  for (const tool of ['emcc', 'emcmake', 'cmake', 'curl']) {
    try {
      execFileSync('sh', ['-c', `command -v ${tool}`], { stdio: 'ignore' });
    } catch {
      return `${tool} not found: apt-get install emscripten cmake curl`;
    }
  }
  return null;
}

function stale(): boolean {
  if (!existsSync(ODE_ENGINE_PATH) || !existsSync(ODE_ORACLE_WASM)) return true;
  const built = Math.min(statSync(ODE_ENGINE_PATH).mtimeMs, statSync(ODE_ORACLE_WASM).mtimeMs);
  return SOURCES.some((f) => statSync(f).mtimeMs > built);
}

const sleep = (ms: number) => Atomics.wait(new Int32Array(new SharedArrayBuffer(4)), 0, 0, ms);

/** The lock's builder died (killed mid-build): its lock is no one's. */
function lockAbandoned(): boolean {
  try {
    process.kill(Number(readFileSync(join(LOCK, 'pid'), 'utf8')), 0);
    return false;
  } catch (e) {
    // no pid file yet: the builder is between mkdir and writing it
    return (e as NodeJS.ErrnoException).code === 'ESRCH';
  }
}

/** The engine's path, built first when it is missing or older than a source. Throws OdeBuildError. */
export function ensureOdeEngineBuilt(): string {
  if (!stale()) return ODE_ENGINE_PATH;
  const why = odeBuildUnavailable();
  if (why) throw new OdeBuildError(`ODE's engine cannot be built: ${why}`);
  mkdirSync(join(ODE_DIR, 'build'), { recursive: true });
  const start = Date.now();
  // mkdir is atomic: one builder; the others wait for it to finish, then find the build fresh
  for (;;) {
    try {
      mkdirSync(LOCK);
      writeFileSync(join(LOCK, 'pid'), String(process.pid));
      break;
    } catch {
      if (lockAbandoned()) {
        rmSync(LOCK, { recursive: true, force: true });
        continue;
      }
      if (Date.now() - start > LOCK_WAIT_MS) throw new OdeBuildError(`another build has held ${LOCK} for ${LOCK_WAIT_MS / 60_000} min: remove it if no build is running`);
      sleep(2000);
      if (!stale()) return ODE_ENGINE_PATH;
    }
  }
  try {
    if (!stale()) return ODE_ENGINE_PATH;
    execFileSync('bash', [join(ODE_DIR, 'build.sh')], { stdio: ['ignore', 'ignore', 'pipe'] });
  } catch (e) {
    const stderr = (e as { stderr?: Buffer }).stderr?.toString() ?? '';
    throw new OdeBuildError(`building ODE's engine failed: ${stderr.trim().split('\n').slice(-15).join('\n') || (e as Error).message}`);
  } finally {
    rmSync(LOCK, { recursive: true, force: true });
  }
  return ODE_ENGINE_PATH;
}
