/**
 * When and what ODE warns while it simulates a run's generation bests (the
 * census's "N engine warnings"): each best replayed by shared/simulate.ts,
 * the step of each warning (before or after scoring starts) and the fastest
 * box within 50 steps of it, a blow-up's mark; and, where the oracle builds,
 * the text of the first warning from the native oracle over the same world.c
 * (the wasm engine counts messages but keeps no text).
 *
 *   node --import tsx tests/bench/engine-warnings.ts --db data/ode-a.db --run 1 [--from G] [--to G] [--every N] [--json]
 */
import { oracleEvaluate, oracleUnavailable } from '../../server/oracle.ts';
import { loadNodeKernel } from '../../server/node-engine.ts';
import { STATE_STRIDE } from '../../shared/kernel.ts';
import { Simulation } from '../../shared/simulate.ts';
import { oracleParams } from '../../shared/worlds.ts';
import { openRunBests } from './run-bests.ts';

const WINDOW = 50;
const { archive, engine, bests, json, params: runParams } = await openRunBests();
const withOracle = runParams.sim.engine === 'ode' && oracleUnavailable() === null;
const kernel = withOracle ? await loadNodeKernel() : null;
const rows = [];
for (const { creature: c, params } of bests) {
  const sim = new Simulation(engine, c.genome, params);
  const speeds: number[] = [];
  const at: number[] = [];
  try {
    const n = sim.body.limbs.length;
    let seen = 0;
    do {
      let fastest = 0;
      for (let i = 0; i < n; i++) {
        const o = i * STATE_STRIDE;
        fastest = Math.max(fastest, Math.hypot(sim.state[o + 7], sim.state[o + 8], sim.state[o + 9]));
      }
      speeds.push(fastest);
      // a warning counted now was given by the physics step that led to this state
      for (const w = sim.engineWarnings(); seen < w; seen++) at.push(sim.stepIndex);
    } while (sim.step()); // false without stepping the world: the last state was read above
  } finally {
    sim.dispose();
  }
  const warnings = at.map((step) => ({ step, beforeScoring: step <= sim.settleSteps, fastestNearby: Math.max(...speeds.slice(Math.max(0, step - WINDOW), step + WINDOW + 1)) }));
  const oracle = kernel && at.length ? (await oracleEvaluate([c.genome], oracleParams(params), { kernel, concurrency: 1 }))[0] : null;
  const row = { generation: c.generation, id: c.id, warnings, fastestOverall: Math.max(...speeds), oracleMessages: oracle?.odeMessages ?? null, firstOracleMessage: oracle?.firstOdeMessage ?? null };
  rows.push(row);
  if (!json && at.length) {
    const list = warnings.map((w) => `step ${w.step}${w.beforeScoring ? ' (settling)' : ''}, fastest box within ${WINDOW} steps ${w.fastestNearby.toFixed(2)} m/s`).join('; ');
    const said = oracle ? `; the oracle: ${oracle.odeMessages} × "${oracle.firstOdeMessage}"` : '';
    console.log(`gen ${String(c.generation).padStart(3)}  #${c.id}  ${at.length} warnings of ${sim.stepIndex} steps (scoring from step ${sim.settleSteps}): ${list}; fastest box overall ${row.fastestOverall.toFixed(2)} m/s${said}`);
  }
}
if (!json) console.log(`${rows.filter((r) => r.warnings.length).length} of ${rows.length} bests drew engine warnings`);
if (json) console.log(JSON.stringify(rows));
archive.close();
