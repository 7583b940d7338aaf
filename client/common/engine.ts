/**
 * Loads the simulation engines in the browser: the same Rapier build, C
 * kernel and, for an ODE creature, ODE module as the Node workers (the ODE
 * module from the server, GET /api/engines/ode.wasm, since it is built on
 * the machine and not part of the client bundle).
 */
import kernelUrl from '../../wasm/kernel.wasm?url';
import { type Engine, loadEngine } from '../../shared/engine.ts';
import type { SimParams } from '../../shared/params.ts';
import { apiUrl } from './api.ts';

let kernel: Promise<ArrayBuffer> | null = null;
let ode: Promise<ArrayBuffer> | null = null;

async function bytesOf(url: string, what: string): Promise<ArrayBuffer> {
  const r = await fetch(url);
  if (!r.ok) {
    // the server says why (e.g. ODE is not built, and how to build it)
    const why = await r
      .json()
      .then((b: { error?: string }) => b.error)
      .catch(() => undefined);
    throw new Error(`cannot load ${what} (${r.status} ${r.statusText})${why ? `: ${why}` : ''}`);
  }
  return r.arrayBuffer();
}

export function loadBrowserEngine(sim: Pick<SimParams, 'rapierBuild' | 'engine'>): Promise<Engine> {
  kernel ??= bytesOf(kernelUrl, 'the kernel');
  kernel.catch(() => (kernel = null));
  if (sim.engine === 'ode') {
    ode ??= bytesOf(apiUrl('engines/ode.wasm'), "ODE's engine");
    ode.catch(() => (ode = null));
  }
  const odeBytes = sim.engine === 'ode' ? ode : null;
  return Promise.all([kernel, odeBytes]).then(([k, o]) => loadEngine(sim.rapierBuild, k, o ?? undefined));
}
