/** A gait worker thread (./gait-service.ts): replays each job it is sent with the gait accumulator, one engine per Rapier build. */
import type { Engine } from '../shared/engine.ts';
import type { RapierBuild } from '../shared/params.ts';
import { measureGait } from './gait-service.ts';
import { loadNodeEngine } from './node-engine.ts';
import { serveJobs } from './pool.ts';

const engines = new Map<RapierBuild, Promise<Engine>>();
serveJobs(async ({ genome, params }) => {
  const build = params.sim.rapierBuild;
  let engine = engines.get(build);
  if (!engine) engines.set(build, (engine = loadNodeEngine(build)));
  return measureGait(await engine, genome, params);
});
