/** `upright stats`: N random creatures scored by a preset's fitness. */
import { SEED_RANGE } from '../../shared/run-params.ts';
import { type EvolutionParams, evaluationParamsFor } from '../../shared/evolution.ts';
import { oracleParams } from '../../shared/worlds.ts';
import { engineMissingFor, loadNodeKernel } from '../node-engine.ts';
import { WorkerPool } from '../pool.ts';
import { UsageError, command, intOption, runParamsOption, workersOption } from './common.ts';

export default command({
  name: 'stats',
  help: [
    "score N random creatures (a run's first N generation-0 tries) by P's fitness at",
    'generation G: count, mean, sd, median, max, share ≥ 0.5 and ≥ 10, flagged (by flag)',
  ],
  options: {
    preset: { type: 'string', value: 'P', required: true, help: 'the preset whose fitness scores them (listed below)' },
    random: { type: 'string', value: 'N', required: true, help: 'how many random creatures' },
    seed: { type: 'string', value: 'S', help: 'the seed of the run whose tries they are (default 1)' },
    generation: { type: 'string', value: 'G', help: 'the generation whose evaluation scores them (default 0)' },
    world: { type: 'string', value: 'W', help: 'the world (default metric)' },
    engine: { type: 'string', value: 'rapier|ode-wasm|ode', help: "the physics engine: Rapier, ODE's WebAssembly engine (sim.engine ode: what a run of --world authors-ode evolves in), or the native ODE oracle (docs/oracle.md); default: the world's own" },
    workers: { type: 'string', value: 'W', help: 'threads (default: one per core)' },
    set: { type: 'string', multiple: true, value: 'PATH=VALUE', help: 'any run parameter by its path (docs/parameters.md)' },
    json: { type: 'boolean', help: 'print the figures as JSON' },
  },
  async run(values) {
    const count = intOption(values.random, 'random', undefined, 1, 1_000_000);
    const seed = intOption(values.seed, 'seed', 1, SEED_RANGE.min, SEED_RANGE.max);
    const generation = intOption(values.generation, 'generation', 0, 0, 100000);
    const workers = workersOption(values.workers);
    const { preset, world, params: worldParams } = runParamsOption(values);
    const engine = values.engine ?? (worldParams.sim.engine === 'ode' ? 'ode-wasm' : 'rapier');
    if (engine !== 'rapier' && engine !== 'ode' && engine !== 'ode-wasm') throw new UsageError(`--engine must be rapier, ode-wasm or ode, got "${engine}"`);
    // the pool evaluates in the parameters' own engine
    const { engine: _own, ...rapierSim } = worldParams.sim;
    const params: EvolutionParams = { ...worldParams, sim: engine === 'ode-wasm' ? { ...rapierSim, engine: 'ode' } : rapierSim };
    const missing = engineMissingFor(params.sim);
    if (missing) throw new UsageError(`--engine ode-wasm: ${missing}`);
    const kernel = await loadNodeKernel();
    const { randomStats, randomCreatures, statsOf } = await import('../stats.ts');
    let stats;
    if (engine === 'ode') {
      const { oracleEvaluate, oracleUnavailable } = await import('../oracle.ts');
      const why = oracleUnavailable();
      if (why) throw new UsageError(`--engine ode: the ODE oracle cannot be built here: ${why}`);
      const genomes = randomCreatures(params, seed, count, kernel);
      // the oracle is the authors' world as they ran it: 1 ms steps, whatever dt Rapier uses
      const odeParams = oracleParams(evaluationParamsFor(params, generation));
      stats = statsOf(await oracleEvaluate(genomes, odeParams, { kernel, concurrency: workers }));
    } else {
      const pool = await WorkerPool.create(workers === undefined ? {} : { workers });
      try {
        ({ stats } = await randomStats(pool, params, { seed, count, generation, kernel }));
      } finally {
        await pool.close();
      }
    }
    const out = { preset, world, engine, seed, generation, ...stats };
    if (values.json) process.stdout.write(JSON.stringify(out) + '\n');
    else {
      const pct = (x: number) => `${(100 * x).toFixed(2)}%`;
      const kinds = Object.entries(stats.flaggedBy).map(([k, n]) => `${k} ${n}`);
      process.stdout.write(
        `${count} random creatures, ${preset} at generation ${generation}, ${world} world (${engine}): mean ${stats.mean.toPrecision(4)}, sd ${stats.sd.toPrecision(4)}, ` +
          `median ${stats.median.toPrecision(4)}, max ${stats.max.toPrecision(4)}, ≥ 0.5: ${pct(stats.shareAtLeast['0.5'])}, ≥ 10: ${pct(stats.shareAtLeast['10'])}, flagged ${stats.flagged}${kinds.length ? ` (${kinds.join(', ')})` : ''}\n`,
      );
    }
  },
});
