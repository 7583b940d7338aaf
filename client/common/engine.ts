/**
 * Loads the simulation engines in the browser: the same Rapier build, C
 * kernel and, for an ODE creature, ODE module as the Node workers. ODE's is
 * built on the machine, not bundled: the client build copies it beside the
 * pages when it is built (so a static copy of the client has it too), and
 * the server serves it at GET /api/engines/ode.wasm, or says how to build it.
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

/**
 * One engine per Rapier build and physics engine for the page: the dashboard
 * films many creatures one after another, and compiling the modules again
 * for each costs more than filming a short one. Sharing is safe: every
 * creature has its own worlds and kernel context (as in a Node worker).
 */
const engines = new Map<string, Promise<Engine>>();

export function loadBrowserEngine(sim: Pick<SimParams, 'rapierBuild' | 'engine'>): Promise<Engine> {
  const key = `${sim.rapierBuild}|${sim.engine ?? 'rapier'}`;
  let engine = engines.get(key);
  if (!engine) {
    engine = loadFresh(sim);
    engines.set(key, engine);
    // a failure (e.g. ODE not built yet) is not cached: the next creature tries again
    engine.catch(() => engines.delete(key));
  }
  return engine;
}

function loadFresh(sim: Pick<SimParams, 'rapierBuild' | 'engine'>): Promise<Engine> {
  kernel ??= bytesOf(kernelUrl, 'the kernel');
  kernel.catch(() => (kernel = null));
  if (sim.engine === 'ode') {
    ode ??= bytesOf(new URL('ode-engine.wasm', document.baseURI).href, "ODE's engine").catch(() => bytesOf(apiUrl('engines/ode.wasm'), "ODE's engine"));
    ode.catch(() => (ode = null));
  }
  const odeBytes = sim.engine === 'ode' ? ode : null;
  return Promise.all([kernel, odeBytes]).then(([k, o]) => loadEngine(sim.rapierBuild, k, o ?? undefined));
}
