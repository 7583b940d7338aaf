import { loadNodeEngine, loadNodeEngineFor } from '../../server/node-engine.ts';
import { ensureOdeEngineBuilt } from '../../server/ode-build.ts';
import { DEFAULT_SIM_PARAMS, type RapierBuild, type SimParams } from '../../shared/params.ts';
import type { Engine } from '../../shared/engine.ts';

export const engine = (build: RapierBuild = DEFAULT_SIM_PARAMS.rapierBuild): Promise<Engine> => loadNodeEngine(build);

/** The engine creatures of these parameters need; ODE's is built first when they need it and it is not (minutes, once). */
export function engineFor(sim: SimParams): Promise<Engine> {
  if (sim.engine === 'ode') ensureOdeEngineBuilt();
  return loadNodeEngineFor(sim);
}

/** Float64 bit patterns of every number in a JSON-able value, so comparisons are to the bit. */
export function bits(value: unknown): unknown {
  if (typeof value === 'number') {
    const v = new DataView(new ArrayBuffer(8));
    v.setFloat64(0, value);
    return `f64:${v.getBigUint64(0).toString(16)}`;
  }
  if (Array.isArray(value)) return value.map(bits);
  if (value && typeof value === 'object') return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, bits(v)]));
  return value;
}
