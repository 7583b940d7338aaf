/**
 * Why does an ODE run's cost per simulated second grow while its creatures
 * keep the same number of boxes? One guess: more ground contacts per step
 * (fallen towers lying on the ground), since each contact point adds rows to
 * ODE's LCP. This bench scores a sample of each chosen generation's new
 * creatures in the native oracle (server/oracle.ts) and prints their contact
 * points per physics step beside what the run itself spent on that
 * generation: its wall time (since the previous generation was written) per
 * simulated second evaluated. A generation that spans a pause between
 * sittings shows the pause in its wall time; read those out.
 *
 *   node --import tsx tests/bench/contacts.ts --db data/ode-a.db --run 1 --from 2 --to 62 --every 10 [--sample 15] [--json]
 *
 * --sample N takes the new (non-elite) creatures whose index is a multiple of
 * N. Contact points are deterministic; the oracle's µs per step is not (it is
 * timed on whatever else the machine is doing).
 */
import { loadNodeKernel } from '../../server/node-engine.ts';
import { oracleEvaluate } from '../../server/oracle.ts';
import { evaluationParamsFor } from '../../shared/evolution.ts';
import { oracleParams } from '../../shared/worlds.ts';
import { openRun } from './run-bests.ts';

const { archive, runId, params, from, to, every, json, options } = openRun({ sample: { type: 'string' } }, { from: 1, every: 10 });
const sample = Number(options.sample ?? 15);
// generation 0 has no previous generation to time its wall against
if (from < 1) throw new Error(`--from must be a generation ≥ 1, got ${from}`);
if (!Number.isInteger(sample) || sample < 1) throw new Error(`--sample must be a whole number ≥ 1, got ${options.sample}`);
const stats = new Map(archive.generationStats(runId).map((s) => [s.generation, s]));
const kernel = await loadNodeKernel();
const mean = (xs: number[]) => xs.reduce((a, b) => a + b, 0) / xs.length;
const rows = [];
for (let g = from; g <= to && stats.get(g)?.complete; g += every) {
  const prev = stats.get(g - 1);
  const all = archive.creaturesOf(runId, g).filter((c) => !c.elite);
  const simulated = all.reduce((s, c) => s + c.simSeconds, 0);
  const wall = prev ? (Date.parse(stats.get(g)!.updatedAt) - Date.parse(prev.updatedAt)) / 1000 : NaN;
  const picked = all.filter((c) => c.index % sample === 0);
  if (!picked.length) throw new Error(`generation ${g} has no new creature whose index is a multiple of ${sample}: take a smaller --sample`);
  const t0 = performance.now();
  const out = await oracleEvaluate(
    picked.map((c) => c.genome),
    oracleParams(evaluationParamsFor(params, g)),
    { kernel, concurrency: 1 },
  );
  const seconds = (performance.now() - t0) / 1000;
  const perStep = out.map((o) => o.contactPoints / Math.max(1, o.steps));
  const row = {
    generation: g,
    creatures: picked.map((c) => c.id),
    contactPointsPerStep: perStep,
    meanContactPointsPerStep: mean(perStep),
    boxes: out.map((o) => o.limbs),
    oracleMicrosecondsPerStep: (seconds * 1e6) / out.reduce((s, o) => s + o.steps, 0),
    runWallSeconds: wall,
    runSimulatedSeconds: simulated,
    runWallPerSimulatedSecond: wall / simulated,
  };
  rows.push(row);
  if (!json) {
    console.log(
      `gen ${String(g).padStart(3)}: contact points per step ${perStep.map((x) => x.toFixed(1)).join(' ')} (mean ${row.meanContactPointsPerStep.toFixed(2)}), boxes ${row.boxes.join(' ')}; oracle ${row.oracleMicrosecondsPerStep.toFixed(0)} µs/step | run: ${wall.toFixed(0)} s for ${simulated.toFixed(0)} simulated s = ${row.runWallPerSimulatedSecond.toFixed(3)} s/s`,
    );
  }
}
if (json) console.log(JSON.stringify(rows, null, 2));
archive.close();
