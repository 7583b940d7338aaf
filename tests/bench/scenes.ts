/**
 * Simple scenes in the authors' world, Rapier against the ODE oracle
 * (docs/RESULTS.md, "The authors' world"; tolerances fixed there first):
 *   - a dropped box (a torso with a head on top): the head's resting height;
 *   - a toppling stilt (a 3 m limb upright on a small torso, held only by its
 *     motor's brake, the head off its side): the height the head lost in 2.5 s;
 *   - a motorised hinged pair (a torso and one limb on a vertical hinge, a
 *     constant motor target): the hinge's angular speed at 0.5 s;
 *   - a loaded hinge (a torso lying on the ground, a limb each side on a
 *     horizontal hinge, both driven down at a constant target onto the ground,
 *     so the motors lift the body through the hinges): the head's greatest
 *     rise above its height at the settle's end within 1.5 s.
 *
 *   node --import tsx tests/bench/scenes.ts [--set PATH=VALUE]...
 */
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import type { Genome } from '../../shared/genome.ts';
import type { EvaluationParams } from '../../shared/params.ts';
import { Simulation } from '../../shared/simulate.ts';
import { applySettings, evaluationParamsFor, presetParams } from '../../shared/evolution.ts';
import { AUTHORS_DT, oracleParams } from '../../shared/worlds.ts';
import { loadNodeEngineFor } from '../../server/node-engine.ts';
import { ensureOracleBuilt } from '../../server/oracle.ts';
import { phenotypeOf } from '../../server/phenotype.ts';
import { gene, genome } from '../helpers/genomes.ts';

const { values } = parseArgs({ options: { set: { type: 'string', multiple: true } } });
const base = applySettings(presetParams('paper-b', {}, 'authors'), [...(values.set ?? []), 'fitness.baseSeconds=3']);
const params: EvaluationParams = evaluationParamsFor(base, 0);
const engine = await loadNodeEngineFor(params.sim);
const oracle = ensureOracleBuilt();
const dir = mkdtempSync(join(tmpdir(), 'scenes-'));

/** A constant motor target: a hidden neuron with no inputs outputs sigmoid(threshold); the actuator weighs it. */
const constantDrive = (w: number) => ({ neurons: [{ fn: 'sigmoid' as const, threshold: 0.5, inputs: [] }], actuator: [[0, 7, w] as const] });

type Measure = 'rest' | 'fall' | 'hinge' | 'rise';
const scenes: { name: string; genome: Genome; measure: Measure }[] = [
  {
    name: 'dropped box (head resting height, m)',
    genome: genome(gene('TORSO', -1, { size: [1.2, 0.4, 1.2] }), gene('HEAD', 0, { size: [0.4, 0.4, 0.4], attach: [0, Math.PI / 2] })),
    measure: 'rest',
  },
  {
    name: 'toppling stilt (height the head lost in 2.5 s, m)',
    genome: genome(
      gene('TORSO', -1, { size: [0.4, 0.3, 0.4] }),
      // upright on a hinge that only the motor's brake (target 0) holds; the head hangs off its side
      gene('LIMB', 0, { size: [3, 0.2, 0.2], attach: [0, Math.PI / 2], joint: { axis: 0, min: -2.3, max: 2.3 } }),
      gene('HEAD', 1, { size: [0.3, 0.3, 0.3], attach: [Math.PI / 2, 0] }),
    ),
    measure: 'fall',
  },
  {
    name: 'motorised hinged pair (hinge speed at 0.5 s, rad/s)',
    genome: genome(
      gene('TORSO', -1, { size: [1.2, 0.4, 1.2] }),
      gene('HEAD', 0, { size: [0.3, 0.3, 0.3], attach: [0, Math.PI / 2] }),
      gene('LIMB', 0, { size: [0.8, 0.2, 0.3], attach: [Math.PI / 2, 0], joint: { axis: 0, min: -2.3, max: 2.3 }, ...constantDrive(0.5) }),
    ),
    measure: 'hinge',
  },
  // the target: −1.8 rad/s, as the pair's; and −6 rad/s, the most a brain can ask (kernel.c: 6 · tanh)
  ...[
    ['loaded hinge (the head\'s greatest rise in 1.5 s, m)', -0.5],
    ['loaded hinge at full drive (the same, m)', -5],
  ].map(([name, w]) => ({
    name: name as string,
    genome: genome(
      gene('TORSO', -1, { size: [1.2, 0.4, 1.2] }),
      gene('HEAD', 0, { size: [0.3, 0.3, 0.3], attach: [0, Math.PI / 2] }),
      // out of the side, hinged across the limb (a horizontal axis), mirrored on the other side;
      // a negative target turns both tips down onto the ground
      gene('LIMB', 0, { size: [0.8, 0.2, 0.3], attach: [Math.PI / 2, 0], reflect: true, joint: { axis: Math.PI / 2, min: -2.3, max: 2.3 }, ...constantDrive(w as number) }),
    ),
    measure: 'rise' as const,
  })),
];

type Sample = { t: number; head: number[]; rotation: number[]; angvel: number[] };

function rapier(g: Genome): Sample[] {
  const sim = new Simulation(engine, g, params);
  const out: Sample[] = [];
  try {
    do {
      if (sim.stepIndex >= sim.settleSteps) {
        const n = sim.body.limbs.length;
        const rotation: number[] = [];
        const angvel: number[] = [];
        for (let i = 0; i < n; i++) {
          const o = i * 13;
          rotation.push(...sim.state.slice(o + 3, o + 7));
          angvel.push(...sim.state.slice(o + 10, o + 13));
        }
        out.push({ t: sim.simSeconds, head: [...sim.box(sim.headIndex).center], rotation, angvel });
      }
    } while (sim.step());
  } finally {
    sim.dispose();
  }
  return out;
}

function ode(g: Genome, name: string): Sample[] {
  const p = oracleParams(params);
  const file = join(dir, `${name.replace(/\W+/g, '-')}.json`);
  const trace = join(dir, `${name.replace(/\W+/g, '-')}.trace`);
  writeFileSync(file, JSON.stringify(phenotypeOf(g, p, engine.kernel)));
  execFileSync(oracle, ['--trace', trace, file], { stdio: ['ignore', 'ignore', 'inherit'] });
  return readFileSync(trace, 'utf8')
    .trim()
    .split('\n')
    .map((l) => JSON.parse(l) as { step: number; head: number[]; rotation: number[]; angvel: number[] })
    .map((f) => ({ t: f.step * AUTHORS_DT, head: f.head, rotation: f.rotation, angvel: f.angvel }));
}

function measure(kind: Measure, s: Sample[]): number {
  if (kind === 'rest') return s.find((x) => x.t >= 1)!.head[1];
  if (kind === 'rise') return Math.max(...s.filter((x) => x.t <= s[0].t + 1.5).map((x) => x.head[1])) - s[0].head[1];
  if (kind === 'fall') {
    const z0 = s[0].head[1];
    const end = s.find((x) => x.t >= s[0].t + 2.5)!;
    return z0 - end.head[1];
  }
  // limb 2's spin about the vertical relative to the torso's (the hinge is vertical at the start)
  const x = s.find((v) => v.t >= 0.5)!;
  return x.angvel[2 * 3 + 1] - x.angvel[1];
}

console.log(`authors' world, Rapier dt ${params.sim.dt} s, ODE dt ${AUTHORS_DT} s${values.set?.length ? `, ${values.set.join(' ')}` : ''}`);
console.log('| scene | Rapier | ODE | difference |');
console.log('|---|---|---|---|');
for (const sc of scenes) {
  const r = measure(sc.measure, rapier(sc.genome));
  const o = measure(sc.measure, ode(sc.genome, sc.name));
  const diff = sc.measure === 'rest' ? `${((r - o) * 1000).toFixed(1)} mm` : `${((100 * (r - o)) / o).toFixed(0)}%`;
  console.log(`| ${sc.name} | ${r.toFixed(4)} | ${o.toFixed(4)} | ${diff} |`);
}
