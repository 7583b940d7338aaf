/**
 * One archived creature frame by frame in Rapier and in ODE (the oracle),
 * side by side: the head's height and vertical speed, the deepest penetration
 * into the ground, the hinges' largest stretch (their anchors' distance) and
 * the boxes on the ground. For reading what one engine does that the other
 * does not (docs/RESULTS.md, "Do the evolved creatures move the same in
 * ODE?"); times are simulated seconds from the start.
 *
 *   node --import tsx tests/bench/frames.ts --db DB --id N [--from S] [--to S] [--every K] [--oracle "ARGS"] [--set PATH=VALUE]...
 *
 * --every K: one row every K of the oracle's 1 ms frames (default 10); Rapier
 * rows are at its own step nearest those times. Both engines run without the
 * run's fitness rules (they do not change the physics, only when a run may
 * stop). --oracle passes options to ode-oracle, split at spaces; --set changes
 * the run's parameters for Rapier (and for ODE where the phenotype carries them).
 */
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { Archive } from '../../server/archive.ts';
import { loadNodeEngineFor } from '../../server/node-engine.ts';
import { ensureOracleBuilt, fitnessExtensionsOn, withoutFitnessExtensions } from '../../server/oracle.ts';
import { phenotypeOf } from '../../server/phenotype.ts';
import { execFileSync } from 'node:child_process';
import { applySettings, evaluationParamsFor, evolutionParamsSchema } from '../../shared/evolution.ts';
import { STATE_STRIDE } from '../../shared/kernel.ts';
import { Simulation } from '../../shared/simulate.ts';
import { type Box, type Quat, type Vec3, boxBottom } from '../../shared/geometry.ts';
import { AUTHORS_DT, oracleParams } from '../../shared/worlds.ts';

const { values } = parseArgs({
  options: { db: { type: 'string' }, id: { type: 'string' }, from: { type: 'string' }, to: { type: 'string' }, every: { type: 'string' }, oracle: { type: 'string' }, set: { type: 'string', multiple: true } },
});
const archive = Archive.open(values.db ?? 'data/upright.db');
const creature = archive.getCreature(Number(values.id));
if (!creature) throw new Error(`no creature ${values.id} in ${values.db}`);
const run = archive.getRun(creature.runId);
if (!run) throw new Error(`creature ${creature.id} names run ${creature.runId}, which is not in the archive`);
archive.close();
const bred = evaluationParamsFor(applySettings(evolutionParamsSchema.parse(run.params), values.set ?? []), creature.generation);
const params = fitnessExtensionsOn(bred).length ? withoutFitnessExtensions(bred) : bred;
const from = Number(values.from ?? 0);
const to = Number(values.to ?? Infinity);
const every = Number(values.every ?? 10);
if (!(from >= 0) || !(to > from) || !Number.isInteger(every) || every < 1) throw new Error('--from S --to S need 0 ≤ S < S, --every a whole number ≥ 1');
const engine = await loadNodeEngineFor(params.sim);

type Row = { t: number; headY: number; headVy: number; penetration: number; stretch: number; ground: number[] };

/** How far a box reaches below the ground (0 when it is above). */
const depth = (b: Box) => Math.max(0, -boxBottom(b));

function rapierRows(): Row[] {
  const sim = new Simulation(engine, creature!.genome, params);
  const rows: Row[] = [];
  const h = sim.headIndex * STATE_STRIDE;
  try {
    do {
      const t = sim.simSeconds;
      if (t < from - 1e-9 || t > to + 1e-9) continue;
      rows.push({
        t,
        headY: sim.state[h + 1],
        headVy: sim.state[h + 8],
        penetration: sim.body.limbs.reduce((m, _, i) => Math.max(m, depth(sim.box(i))), 0),
        stretch: sim.jointError().separation,
        ground: [...sim.touching.keys()].filter((i) => sim.touching[i]),
      });
    } while (sim.step());
  } finally {
    sim.dispose();
  }
  return rows;
}

function odeRows(): Row[] {
  const p = oracleParams(params);
  const phenotype = phenotypeOf(creature!.genome, p, engine.kernel);
  const dir = mkdtempSync(join(tmpdir(), 'frames-'));
  try {
    writeFileSync(join(dir, 'p.json'), JSON.stringify(phenotype));
    const args = (values.oracle ?? '').split(/\s+/).filter(Boolean);
    execFileSync(ensureOracleBuilt(), [...args, '--trace', join(dir, 't.jsonl'), join(dir, 'p.json')], { stdio: ['ignore', 'ignore', 'inherit'] });
    const half = phenotype.boxes.map((b) => b.size.map((s) => s / 2) as Vec3);
    return readFileSync(join(dir, 't.jsonl'), 'utf8')
      .trim()
      .split('\n')
      .map((l) => JSON.parse(l) as { step: number; touching: number[]; linvel: number[]; rotation: number[]; position: number[]; stretch: number[] })
      .filter((f) => f.step * AUTHORS_DT >= from - 1e-9 && f.step * AUTHORS_DT <= to + 1e-9)
      .map((f) => ({
        t: f.step * AUTHORS_DT,
        headY: f.position[3 * phenotype.head + 1],
        headVy: f.linvel[3 * phenotype.head + 1],
        penetration: half.reduce((m, hf, i) => Math.max(m, depth({ center: f.position.slice(3 * i, 3 * i + 3) as Vec3, rotation: f.rotation.slice(4 * i, 4 * i + 4) as Quat, half: hf })), 0),
        stretch: Math.max(...f.stretch),
        ground: f.touching.flatMap((on, i) => (on ? [i] : [])),
      }));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

const ode = odeRows();
const rapier = rapierRows();
const at = (t: number) => rapier.reduce((best, r) => (Math.abs(r.t - t) < Math.abs(best.t - t) ? r : best), rapier[0]);
const cell = (r: Row | undefined) =>
  r ? `${r.headY.toFixed(3).padStart(7)} ${r.headVy.toFixed(2).padStart(6)} ${(r.penetration * 1000).toFixed(1).padStart(6)} ${(r.stretch * 1000).toFixed(1).padStart(6)} ${r.ground.join(',').padEnd(14)}` : ''.padEnd(46);
console.log(`creature #${creature.id}, generation ${creature.generation}; Rapier dt ${params.sim.dt} s${values.set?.length ? ` (${values.set.join(' ')})` : ''}, ODE ${AUTHORS_DT} s${values.oracle ? ` (ode-oracle ${values.oracle})` : ''}`);
console.log('heights m, speeds m/s, penetration and stretch mm, ground: box indices');
console.log(`${'t'.padStart(7)} | ${'Rapier: head  vy   pen   stretch ground'.padEnd(46)} | ODE: head  vy   pen   stretch ground`);
for (const o of ode.filter((r) => Math.round(r.t / AUTHORS_DT) % every === 0)) console.log(`${o.t.toFixed(3).padStart(7)} | ${cell(rapier.length ? at(o.t) : undefined)} | ${cell(o)}`);
// over every frame of the window, not only the printed ones
const most = (rows: Row[], k: 'penetration' | 'stretch') => (1000 * Math.max(0, ...rows.map((r) => r[k]))).toFixed(1);
console.log(`over the window: deepest penetration ${most(rapier, 'penetration')} mm in Rapier, ${most(ode, 'penetration')} mm in ODE; largest hinge stretch ${most(rapier, 'stretch')} mm in Rapier, ${most(ode, 'stretch')} mm in ODE`);
