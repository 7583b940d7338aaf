/**
 * Where a simulation step's time goes: `node --import tsx tests/bench/step-parts.ts
 * [--per-world K] [--world metric|authors] [--count N] [--seconds S]`.
 *
 * Without --per-world: the reference set of `npm run bench` (the first 5
 * viable genomes of seed 4242 plus its first 9-limb one), each in a world of
 * its own as evaluate() runs it. With --per-world K: the first N (default 24)
 * viable genomes of seed 4242, K per world as the Node evaluator runs them.
 * Times each part of the step by wrapping it (on the prototypes): Rapier's
 * world.step, reading poses and velocities back, the guards (and inside them
 * the interpenetration and joint checks, run every 0.1 s), the C kernel, the
 * motor calls and the fitness. The wrappers add a little time of their own
 * to every part (two clock reads per call, most to the motor calls, one per
 * joint); read the shares, not the sum. "ours" is the whole step less Rapier's.
 */
import { parseArgs } from 'node:util';
import { loadNodeEngine } from '../../server/node-engine.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { develop } from '../../shared/develop.ts';
import { Rng } from '../../shared/rng.ts';
import { Simulation, evaluate } from '../../shared/simulate.ts';
import { Controller } from '../../shared/kernel.ts';
import { FitnessAccumulator } from '../../shared/fitness.ts';
import { evaluateBatched } from '../../shared/world-batch.ts';
import { parseWorldName, worldEvaluationParams, worldPriors } from '../../shared/worlds.ts';
import type { Genome } from '../../shared/genome.ts';
import { buildBrain } from '../../shared/brain.ts';

const { values } = parseArgs({
  options: { 'per-world': { type: 'string' }, world: { type: 'string' }, count: { type: 'string' }, seconds: { type: 'string' } },
});
const perWorld = values['per-world'] ? Number(values['per-world']) : 0;
const worldName = parseWorldName(values.world);
const engine = await loadNodeEngine('simd-compat');
const params = worldEvaluationParams(worldName, {
  sim: { rapierBuild: 'simd-compat' },
  fitness: values.seconds ? { baseSeconds: Number(values.seconds) } : {},
});
const priors = worldPriors(worldName);
const set: Genome[] = [];
if (perWorld) {
  for (let i = 0; set.length < Number(values.count ?? 24); i++) set.push(randomGenome(Rng.from(4242, i), engine.kernel, priors).genome);
} else {
  let nine: Genome | null = null;
  for (let i = 0; set.length < 5 || !nine; i++) {
    const g = randomGenome(Rng.from(4242, i), engine.kernel, priors).genome;
    if (set.length < 5) set.push(g);
    else if (develop(g, engine.kernel).limbs.length === 9) nine = g;
  }
  set.push(nine);
}

const micros: Record<string, number> = {};
let timing = false;
type Fn = (...a: unknown[]) => unknown;
function time(proto: object, name: string, label: string) {
  const p = proto as Record<string, Fn>;
  const raw = p[name];
  p[name] = function (this: unknown, ...a: unknown[]) {
    if (!timing) return raw.apply(this, a);
    const t = performance.now();
    const r = raw.apply(this, a);
    micros[label] = (micros[label] ?? 0) + (performance.now() - t) * 1000;
    return r;
  };
}
// the raw joint set's class, from a throwaway world
const probe = new engine.rapier.World({ x: 0, y: 0, z: 0 });
const rawJointsProto = Object.getPrototypeOf((probe.impulseJoints as unknown as { raw: object }).raw) as object;
probe.free();
time(engine.rapier.World.prototype, 'step', 'rapier world.step');
time(Simulation.prototype, 'readState', 'read state back');
time(Simulation.prototype, 'guard', 'guards (all)');
time(Simulation.prototype, 'maxPenetration', '  interpenetration check');
time(Simulation.prototype, 'jointError', '  joint check');
time(Controller.prototype, 'step', 'C kernel');
time(FitnessAccumulator.prototype, 'step', 'fitness');
time(rawJointsProto, 'jointConfigureMotorVelocity', 'motor calls');

let steps = 0;
let whole = 0;
for (let rep = 0; rep < 3; rep++) {
  timing = rep > 0; // the first pass warms the JIT
  const t = performance.now();
  const results = perWorld ? evaluateBatched(engine, set.map((genome) => ({ genome, params })), { perWorld }).results : set.map((g) => evaluate(engine, g, params));
  if (timing) {
    whole += (performance.now() - t) * 1000;
    steps += results.reduce((n, r) => n + r.steps, 0);
  }
}
micros['whole step'] = whole;
micros['ours (whole − rapier)'] = whole - micros['rapier world.step'];
console.log(`${worldName} world, ${perWorld ? `${perWorld} per world, ${set.length} creatures` : 'one creature per world, the reference set'}; per creature-step:`);
for (const [k, v] of Object.entries(micros)) console.log(`${k.padEnd(26)} ${(v / steps).toFixed(2).padStart(7)} µs/step  ${((100 * v) / whole).toFixed(1).padStart(5)}%`);
console.log(`ours / rapier: ${(micros['ours (whole − rapier)'] / micros['rapier world.step']).toFixed(3)}`);

// Why the two largest parts of ours have a floor. The kernel's work is the model's: per step, a
// tanh per sensor (6 per limb), an atan2 per joint angle, and a tanh or exp per neuron in each of
// the 6 network updates (MODEL.md §3–4). The state read is rapier.js's: a body's pose and
// velocities come out through 4 calls, and Rapier writes each element through a call back into JS.
const brains = set.map((g) => buildBrain(develop(g, engine.kernel)));
const transcendentals = brains.map((b) => 6 * b.nLimbs + (b.nLimbs - 1) + params.sim.brainUpdatesPerStep * b.fn.length);
const limbs = brains.reduce((n, b) => n + b.nLimbs, 0) / brains.length;
console.log(`kernel: ${(transcendentals.reduce((a, b) => a + b, 0) / brains.length).toFixed(0)} tanh/exp/atan2 per step on average (${limbs.toFixed(1)} limbs, ${params.sim.brainUpdatesPerStep} network updates per step)`);
let callbacks = 0;
const counter = new Proxy(new Float64Array(4), {
  set(t, k, v) {
    callbacks++;
    return Reflect.set(t, k, v);
  },
});
const w = new engine.rapier.World({ x: 0, y: -9.81, z: 0 });
const b = w.createRigidBody(engine.rapier.RigidBodyDesc.dynamic());
const rawBodies = (w.bodies as unknown as { raw: Record<string, (h: number, out: unknown) => void> }).raw;
for (const read of ['rbTranslation', 'rbRotation', 'rbLinvel', 'rbAngvel']) rawBodies[read](b.handle, counter);
w.free();
console.log(`state read: 4 Rapier calls and ${callbacks} calls back into JS per body per step (rapier.js has no bulk read of body states)`);
