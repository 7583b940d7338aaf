/** `upright evaluate`: score genomes from a file or stdin. */
import { type Genome, parseGenome } from '../../shared/genome.ts';
import { DEFAULT_SIM_PARAMS, RAPIER_BUILDS, type RapierBuild } from '../../shared/params.ts';
import { boundsOf, formatInterval, numberSchema } from '../../shared/run-params.ts';
import { evaluate } from '../../shared/simulate.ts';
import { worldEvaluationParams } from '../../shared/worlds.ts';
import { loadNodeEngineFor } from '../node-engine.ts';
import { UsageError, command, intOption, readInput, worldOption } from './common.ts';

export default command({
  name: 'evaluate',
  args: 'FILE|-',
  help: ['score a genome (or an array of genomes) from a JSON file or stdin'],
  options: {
    generation: { type: 'string', value: 'G', help: "the generation whose evaluation length and damage weight score it (default 0)" },
    build: { type: 'string', value: 'B', help: `the Rapier build: ${RAPIER_BUILDS.join(', ')} (default ${DEFAULT_SIM_PARAMS.rapierBuild})` },
    dt: { type: 'string', value: 'DT', help: `the physics timestep, s, in ${formatInterval(boundsOf('sim.dt'))} (default: the world's)` },
    world: { type: 'string', value: 'W', help: 'the world it is scored in (default metric)' },
  },
  async run(values, positionals) {
    if (positionals.length !== 1) throw new UsageError('evaluate takes one FILE (or - for stdin)');
    const world = worldOption(values.world);
    const generation = intOption(values.generation, 'generation', 0, 0, 100000);
    const build = (values.build ?? DEFAULT_SIM_PARAMS.rapierBuild) as RapierBuild;
    if (!RAPIER_BUILDS.includes(build)) throw new UsageError(`--build must be one of ${RAPIER_BUILDS.join(', ')}`);
    const sim: { rapierBuild: RapierBuild; dt?: number } = { rapierBuild: build };
    if (values.dt !== undefined) {
      const dt = Number(values.dt);
      const b = boundsOf('sim.dt');
      if (!numberSchema(b).safeParse(dt).success) throw new UsageError(`--dt must be a number in ${formatInterval(b)}, got "${values.dt}"`);
      sim.dt = dt;
    }
    const text = readInput(positionals[0]);
    let data: unknown;
    try {
      data = JSON.parse(text);
    } catch (e) {
      throw new UsageError(`input is not valid JSON: ${(e as Error).message}`);
    }
    const many = Array.isArray(data);
    const items = many ? (data as unknown[]) : [data];
    if (items.length === 0) throw new UsageError('input is an empty array: no genome to evaluate');
    const genomes: Genome[] = items.map((item, i) => {
      try {
        return parseGenome(item);
      } catch (e) {
        throw new UsageError(many ? `genome ${i}: ${(e as Error).message}` : (e as Error).message);
      }
    });
    const params = worldEvaluationParams(world, { sim, generation });
    const engine = await loadNodeEngineFor(params.sim);
    const results = genomes.map((g) => evaluate(engine, g, params));
    const invalid = results.findIndex((r) => r.flags.includes('invalid-body'));
    process.stdout.write(JSON.stringify(many ? results : results[0]) + '\n');
    if (invalid >= 0) {
      throw new UsageError(`genome ${invalid} is not a valid body: ${results[invalid].notes.join('; ')}`);
    }
  },
});
