/**
 * Every featured creature of the shipped gallery's runs replayed to its
 * stored score, bit for bit: the whole of what tests/gallery-shipped.test.ts
 * samples for runs past its replay budget (tests/helpers/gallery-replay.ts).
 *
 *   node --import tsx tests/bench/gallery-replay.ts [--run TITLE-PART] [--file public/gallery.json.gz]
 *
 * Prints, per run: the creatures replayed, how many replay exactly, the
 * wall time; exits 1 if any does not.
 */
import { parseArgs } from 'node:util';
import { readGallery, DEFAULT_GALLERY } from '../../server/gallery.ts';
import { evaluationParamsFor, evolutionParamsSchema } from '../../shared/evolution.ts';
import { evaluate } from '../../shared/simulate.ts';
import { engineFor } from '../helpers/engine.ts';
import { featuredToReplay, replaysExactly } from '../helpers/gallery-replay.ts';

const { values } = parseArgs({ options: { run: { type: 'string' }, file: { type: 'string' } } });
const { gallery } = readGallery(values.file ?? DEFAULT_GALLERY);
const runs = gallery.runs.filter((r) => values.run === undefined || r.title.includes(values.run));
if (runs.length === 0) throw new Error(`no gallery run's title contains "${values.run}"`);
let bad = 0;
for (const run of runs) {
  const params = evolutionParamsSchema.parse(run.params);
  const e = await engineFor(params.sim);
  const all = run.creatures.filter((c) => c.featured !== null);
  const t0 = performance.now();
  let exact = 0;
  for (const c of all) {
    const r = evaluate(e, c.genome, evaluationParamsFor(params, c.generation));
    if (replaysExactly(c, r)) exact++;
    else console.log(`  differs: ${c.featured} (generation ${c.generation}, index ${c.index})`);
  }
  bad += all.length - exact;
  const sampled = featuredToReplay(run);
  console.log(
    `${run.title}: ${exact} of ${all.length} featured replay exactly, ${((performance.now() - t0) / 1000).toFixed(1)} s` +
      (sampled.every === null ? '' : `  (the test replays ${sampled.creatures.length}: every ${sampled.every}th generation's best and the last's)`),
  );
}
process.exit(bad === 0 ? 0 : 1);
