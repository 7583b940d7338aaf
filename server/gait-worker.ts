/** A gait worker thread (./gait-service.ts): replays each job it is sent with the gait accumulator, one engine per Rapier build (and ODE). */
import { measureGait } from './gait-service.ts';
import { loadNodeEngineFor } from './node-engine.ts';
import { serveJobs } from './pool.ts';

serveJobs(async ({ genome, params }) => measureGait(await loadNodeEngineFor(params.sim), genome, params));
