/** Loads the simulation engines in Node: the Rapier build, wasm/kernel.wasm and, for ODE worlds, ODE's module, from disk. */
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { type Engine, loadEngine } from '../shared/engine.ts';
import { Kernel } from '../shared/kernel.ts';
import type { RapierBuild, SimParams } from '../shared/params.ts';

export const KERNEL_PATH = fileURLToPath(new URL('../wasm/kernel.wasm', import.meta.url));
/** Built by wasm/ode/build.sh (npm run build:ode), never committed: ODE's code is not the project's. */
export const BUILT_ODE_ENGINE = fileURLToPath(new URL('../wasm/ode/build/ode-engine.wasm', import.meta.url));

/** The ODE engine this process evaluates with: the build's, or UPRIGHT_ODE_ENGINE's file (read at each call). */
export function odeEnginePath(): string {
  return process.env.UPRIGHT_ODE_ENGINE || BUILT_ODE_ENGINE;
}

let kernelBytes: Uint8Array<ArrayBuffer> | null = null;
export function readKernelBytes(): Uint8Array<ArrayBuffer> {
  kernelBytes ??= new Uint8Array(readFileSync(KERNEL_PATH));
  return kernelBytes;
}

export class OdeEngineMissingError extends Error {
  override name = 'OdeEngineMissingError';
}

/** Why ODE worlds cannot run here (null: they can). */
export function odeEngineMissing(): string | null {
  const path = odeEnginePath();
  return existsSync(path)
    ? null
    : `ODE's WebAssembly engine is not built (${path} is missing): run npm run build:ode (it needs emscripten, cmake and curl, and fetches Debian's ODE 0.16.2 source)`;
}

/** Why creatures of these parameters cannot be evaluated here (null: they can). */
export function engineMissingFor(sim: Pick<SimParams, 'engine'>): string | null {
  return sim.engine === 'ode' ? odeEngineMissing() : null;
}

const odeBytes = new Map<string, Uint8Array<ArrayBuffer>>();
export function readOdeBytes(): Uint8Array<ArrayBuffer> {
  const missing = odeEngineMissing();
  if (missing) throw new OdeEngineMissingError(missing);
  const path = odeEnginePath();
  let bytes = odeBytes.get(path);
  if (!bytes) odeBytes.set(path, (bytes = new Uint8Array(readFileSync(path))));
  return bytes;
}

const engines = new Map<string, Promise<Engine>>();

/** The engine for a Rapier build, with ODE's module when withOde; one per process and kind. */
export function loadNodeEngine(build: RapierBuild, withOde = false): Promise<Engine> {
  const key = `${build}:${withOde ? 'ode' : ''}`;
  let e = engines.get(key);
  if (!e) {
    e = (async () => loadEngine(build, readKernelBytes(), withOde ? readOdeBytes() : undefined))();
    // a failed load (ODE not built) is not kept: building it makes the next call work
    e.catch(() => engines.delete(key));
    engines.set(key, e);
  }
  return e;
}

/** The engine a creature of these parameters needs. */
export function loadNodeEngineFor(sim: Pick<SimParams, 'rapierBuild' | 'engine'>): Promise<Engine> {
  return loadNodeEngine(sim.rapierBuild, sim.engine === 'ode');
}

export function loadNodeKernel(): Promise<Kernel> {
  return Kernel.load(readKernelBytes());
}
