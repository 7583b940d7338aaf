/**
 * Building ODE's WebAssembly engine (wasm/ode/build.sh, npm run build:ode):
 * what it needs, and a build on first use that concurrent callers (test
 * files in parallel workers) wait for instead of repeating. The first build
 * fetches Debian's ODE source and compiles it (minutes); later ones relink
 * in seconds.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, renameSync, rmSync, statSync, writeFileSync } from 'node:fs';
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

/** The pid in a lock directory, or null when it has none (yet). */
function lockPid(dir: string): number | null {
  try {
    return Number(readFileSync(join(dir, 'pid'), 'utf8'));
  } catch {
    return null;
  }
}

function alive(pid: number): boolean {
  try {
    process.kill(pid, 0);
    return true;
  } catch (e) {
    return (e as NodeJS.ErrnoException).code !== 'ESRCH';
  }
}

/** Takes the lock: a directory made whole (the pid inside) and renamed into place, so no one sees it without its pid. */
function takeLock(): boolean {
  const mine = mkdtempSync(join(ODE_DIR, 'build', '.lock-'));
  writeFileSync(join(mine, 'pid'), String(process.pid));
  try {
    renameSync(mine, LOCK);
    return true;
  } catch {
    rmSync(mine, { recursive: true, force: true });
    return false;
  }
}

/** A lock whose builder died (killed mid-build) is moved aside whole, then removed; one taken meanwhile is put back. */
function clearAbandonedLock(): void {
  const pid = lockPid(LOCK);
  if (pid === null || alive(pid)) return;
  const aside = `${LOCK}-abandoned-${process.pid}-${Date.now()}`;
  try {
    renameSync(LOCK, aside);
  } catch {
    return; // someone else moved it first
  }
  if (lockPid(aside) !== pid) {
    // between the check and the move another waiter cleared it and took it: give it back
    try {
      renameSync(aside, LOCK);
    } catch {
      /* a third has the lock by now */
    }
    return;
  }
  rmSync(aside, { recursive: true, force: true });
}

/** The engine's path, built first when it is missing or older than a source. Throws OdeBuildError. */
export function ensureOdeEngineBuilt(): string {
  if (!stale()) return ODE_ENGINE_PATH;
  const why = odeBuildUnavailable();
  if (why) throw new OdeBuildError(`ODE's engine cannot be built: ${why}`);
  mkdirSync(join(ODE_DIR, 'build'), { recursive: true });
  const start = Date.now();
  // one builder (the lock is taken by an atomic rename); the others wait for it, then find the build fresh
  while (!takeLock()) {
    clearAbandonedLock();
    if (Date.now() - start > LOCK_WAIT_MS) throw new OdeBuildError(`another build has held ${LOCK} for ${LOCK_WAIT_MS / 60_000} min: remove it if no build is running`);
    sleep(2000);
    if (!stale()) return ODE_ENGINE_PATH;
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
