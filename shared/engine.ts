/**
 * The WASM engines of a simulation: a Rapier build and the C kernel, and
 * ODE (shared/ode.ts) when sim.engine is 'ode'. Loading is platform-neutral;
 * the caller passes the modules' bytes.
 */
import type { RapierBuild } from './params.ts';
import { Kernel } from './kernel.ts';
import { OdeEngine } from './ode.ts';

export type Rapier = typeof import('@dimforge/rapier3d-compat');

const rapierCache = new Map<RapierBuild, Promise<Rapier>>();

export function loadRapier(build: RapierBuild): Promise<Rapier> {
  let p = rapierCache.get(build);
  if (!p) {
    p = (async () => {
      let mod: { default?: Rapier } & Rapier;
      switch (build) {
        case 'compat':
          mod = (await import('@dimforge/rapier3d-compat')) as never;
          break;
        case 'simd-compat':
          mod = (await import('@dimforge/rapier3d-simd-compat')) as never;
          break;
        case 'deterministic-compat':
          mod = (await import('@dimforge/rapier3d-deterministic-compat')) as never;
          break;
        default:
          throw new Error(`unknown Rapier build ${String(build)}`);
      }
      const R = (mod.default ?? mod) as Rapier;
      await R.init();
      return R;
    })();
    rapierCache.set(build, p);
  }
  return p;
}

export interface Engine {
  readonly build: RapierBuild;
  readonly rapier: Rapier;
  readonly kernel: Kernel;
  /** ODE in WebAssembly: only when the engine was loaded with its bytes (a creature of sim.engine 'ode' needs it). */
  readonly ode?: OdeEngine;
}

export async function loadEngine(build: RapierBuild, kernelBytes: BufferSource, odeBytes?: BufferSource): Promise<Engine> {
  const [rapier, kernel, ode] = await Promise.all([loadRapier(build), Kernel.load(kernelBytes), odeBytes ? OdeEngine.load(odeBytes) : undefined]);
  return ode ? { build, rapier, kernel, ode } : { build, rapier, kernel };
}
