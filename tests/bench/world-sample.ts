/**
 * What random creatures of a world do: the top scorers of N random creatures
 * (a run's first generation-0 tries) with their z0, distance and head-up share.
 *   node --import tsx tests/bench/world-sample.ts [--world authors] [--count 100] [--seed 1] [--set PATH=VALUE]...
 */
import { parseArgs } from 'node:util';
import { applySettings, evaluationParamsFor, presetParams } from '../../shared/evolution.ts';
import { parseWorldName } from '../../shared/worlds.ts';
import { loadNodeKernel } from '../../server/node-engine.ts';
import { WorkerPool } from '../../server/pool.ts';
import { evaluateAllOrdered, randomCreatures, statsOf } from '../../server/stats.ts';

const { values } = parseArgs({
  options: { world: { type: 'string' }, count: { type: 'string' }, seed: { type: 'string' }, set: { type: 'string', multiple: true }, top: { type: 'string' } },
});
const world = parseWorldName(values.world ?? 'authors');
const params = applySettings(presetParams('paper-b', {}, world), values.set ?? []);
const kernel = await loadNodeKernel();
const genomes = randomCreatures(params, Number(values.seed ?? 1), Number(values.count ?? 100), kernel);
const pool = await WorkerPool.create({ workers: 2 });
const results = await evaluateAllOrdered(pool, genomes, evaluationParamsFor(params, 0));
await pool.close();
console.log(JSON.stringify(statsOf(results)));
const order = results.map((r, i) => ({ r, i })).sort((a, b) => b.r.fitness - a.r.fitness);
for (const { r, i } of order.slice(0, Number(values.top ?? 10))) {
  const g = r.gait;
  console.log(
    `#${i} f ${r.fitness.toFixed(3)} A ${r.area.toFixed(3)} D ${r.damage.toExponential(2)} limbs ${r.limbs} headUp ${(100 * g.headAboveFraction).toFixed(0)}% dist ${g.distance.toFixed(2)} m meanH/z0 ${g.meanHeadHeightRatio.toFixed(2)} flags ${r.flags.join(',')}`,
  );
}
