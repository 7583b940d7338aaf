/** `upright phenotype`: a genome's developed body, brain and evaluation parameters for another engine (docs/oracle.md). */
import { parseGenome } from '../../shared/genome.ts';
import { worldEvaluationParams } from '../../shared/worlds.ts';
import { loadNodeKernel } from '../node-engine.ts';
import { PhenotypeError, phenotypeOf } from '../phenotype.ts';
import { UsageError, command, readInput, worldOption } from './common.ts';

export default command({
  name: 'phenotype',
  args: 'FILE|-',
  help: ["print a genome's developed body, brain and evaluation parameters", 'as JSON, for another engine (the ODE oracle, docs/oracle.md)'],
  options: {
    world: { type: 'string', value: 'W', help: 'the world it is developed and scored in (default metric)' },
    generation: { type: 'string', value: 'G', help: 'the generation of its evaluation parameters (default 0)' },
    index: { type: 'string', value: 'K', help: 'the genome of an array to take (default 0)' },
  },
  async run(values, positionals) {
    if (positionals.length !== 1) throw new UsageError('phenotype takes one FILE (or - for stdin)');
    const world = worldOption(values.world);
    const generation = integer(values.generation, 'generation', 0, 100000);
    const index = integer(values.index, 'index', 0, 1e6);
    let data: unknown;
    const text = readInput(positionals[0]);
    try {
      data = JSON.parse(text);
    } catch (e) {
      throw new UsageError(`input is not valid JSON: ${(e as Error).message}`);
    }
    const items = Array.isArray(data) ? data : [data];
    if (index >= items.length) throw new UsageError(`--index ${index}: the input holds ${items.length} genome(s)`);
    const genome = parseGenome(items[index]);
    const kernel = await loadNodeKernel();
    let out;
    try {
      out = phenotypeOf(genome, worldEvaluationParams(world, { generation }), kernel);
    } catch (e) {
      throw e instanceof PhenotypeError ? new UsageError(e.message) : e;
    }
    process.stdout.write(JSON.stringify(out) + '\n');
  },
});

function integer(value: string | undefined, name: string, min: number, max: number): number {
  if (value === undefined) return 0;
  const n = Number(value);
  if (!/^\d+$/.test(value) || n < min || n > max) throw new UsageError(`--${name} must be an integer in [${min}, ${max}], got "${value}"`);
  return n;
}
