/** `upright random`: valid random genomes. */
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { worldPriors } from '../../shared/worlds.ts';
import { loadNodeKernel } from '../node-engine.ts';
import { command, intOption, worldOption } from './common.ts';

export default command({
  name: 'random',
  help: ['print a JSON array of K valid random genomes (born in world W)'],
  options: {
    seed: { type: 'string', value: 'S', required: true, help: 'the seed: the same seed gives the same genomes' },
    count: { type: 'string', value: 'K', help: 'how many (default 1, at most 10000)' },
    world: { type: 'string', value: 'W', help: 'the world whose genome priors they are drawn from (default metric)' },
  },
  async run(values) {
    const seed = intOption(values.seed, 'seed', undefined, 0, Number.MAX_SAFE_INTEGER);
    const count = intOption(values.count, 'count', 1, 1, 10000);
    const priors = worldPriors(worldOption(values.world));
    const kernel = await loadNodeKernel();
    const genomes = Array.from({ length: count }, (_, i) => randomGenome(Rng.from(seed, i), kernel, priors).genome);
    process.stdout.write(JSON.stringify(genomes) + '\n');
  },
});
