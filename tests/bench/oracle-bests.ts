/**
 * A run's generation bests scored again in ODE, the authors' engine (the
 * oracle, server/oracle.ts), beside their archived Rapier scores: does what
 * evolution found in Rapier's authors' world carry over to the engine the
 * paper used? (For runs in the authors' world.) One creature is chaotic in
 * either engine (the two agree on populations of random creatures, not on
 * trajectories: docs/RESULTS.md, "The authors' world"), so read the trend
 * over many creatures, not one pair.
 *
 *   node --import tsx tests/bench/oracle-bests.ts --db data/authors-a-1ms.db --run 1 [--from G] [--to G] [--every N] [--paper-fitness] [--oracle "ARGS"] [--json]
 *
 * The oracle has none of our fitness rules (server/oracle.ts fitnessExtensionsOn):
 * --paper-fitness scores a run bred under them by the printed fitness in ODE,
 * which is then not comparable with the archived score; the head's net
 * horizontal displacement is (the archive's `distance`, Rapier, against the
 * head's end in ODE less its start). --oracle passes options to ode-oracle
 * (split at spaces), e.g. --oracle "--joint-cfm 1e-10 --joint-erp 0.2" for
 * rigid hinges. One oracle process at a time.
 */
import { fitnessExtensionsOn, oracleEvaluate, scoredVariant, withoutFitnessExtensions } from '../../server/oracle.ts';
import { loadNodeKernel } from '../../server/node-engine.ts';
import { phenotypeOf } from '../../server/phenotype.ts';
import { oracleParams } from '../../shared/worlds.ts';
import { openRunBests } from './run-bests.ts';

const { archive, bests, json, options } = await openRunBests({ 'paper-fitness': { type: 'boolean' }, oracle: { type: 'string' } });
const paperFitness = options['paper-fitness'] === true;
const oracleArgs = ((options.oracle as string | undefined) ?? '').split(/\s+/).filter(Boolean);
if (!json && oracleArgs.length) console.log(`ode-oracle ${oracleArgs.join(' ')}`);
const kernel = await loadNodeKernel();
const rows = [];
for (const { creature: c, params: bred } of bests) {
  const removed = paperFitness ? fitnessExtensionsOn(bred) : [];
  const params = oracleParams(removed.length ? withoutFitnessExtensions(bred) : bred);
  const [o] = await oracleEvaluate([c.genome], params, { kernel, concurrency: 1, args: oracleArgs });
  const start = phenotypeOf(c.genome, params, kernel);
  const p0 = start.boxes[start.head].position;
  const end = o.head;
  const moved = typeof end[0] === 'number' && typeof end[2] === 'number' ? Math.hypot(end[0] - p0[0], end[2] - p0[2]) : null;
  const variant = scoredVariant(o, params);
  const row = {
    generation: c.generation,
    id: c.id,
    rapier: c.fitness,
    rapierDistance: c.gait.distance,
    ode: o.fitness,
    odeArea: variant.area,
    odeDamage: variant.damage,
    odeDistance: moved,
    z0: o.z0,
    headEnd: end[1],
    removedRules: removed,
    flags: o.flags,
  };
  rows.push(row);
  if (!json) {
    const f = (x: number) => x.toFixed(2).padStart(9);
    const m = (x: number | null) => (x === null ? '?' : x.toFixed(2));
    console.log(
      `gen ${String(c.generation).padStart(3)}  #${c.id}  Rapier ${f(c.fitness)}, head ${m(c.gait.distance)} m  |  ODE ${f(o.fitness)}, head ${m(moved)} m (area ${variant.area.toFixed(2)}, damage ${variant.damage.toFixed(2)}, z0 ${o.z0.toFixed(2)} m, head at the end ${m(typeof end[1] === 'number' ? end[1] : null)} m)${o.flags.length ? `  flagged: ${o.flags.join(', ')}` : ''}`,
    );
  }
}
if (!json && paperFitness) console.log('(ODE scored by the printed fitness: the run\'s own rules are not in the oracle)');
if (json) console.log(JSON.stringify(rows));
archive.close();
