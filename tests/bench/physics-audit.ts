/**
 * How close a creature lives to the physics' limits. `node --import tsx
 * tests/bench/physics-audit.ts [FIXTURE...]` (default: the tumbler, stepper,
 * toppler and catapult fixtures), or `--random N` for N random creatures
 * (seed 4242) under generation 0's default parameters, summarised. Replays each with its archived parameters
 * and, at every step, compares the change of kinetic (linear and rotational)
 * plus potential energy with a generous bound on the motors' work,
 * Σ_joints F_max·|ω_child − ω_parent|·dt (the motor acts on the hinge axis
 * only, so its real work is at most this). Internal forces and ideal joints
 * do no work and contacts without restitution only take energy away, so a
 * step above the bound is energy from the solver: an exploit, not a gait.
 * Also the fastest spin of any limb, the share of steps with two limbs more
 * than 2 cm inside each other, and the worst hinge twist, beside the guards'
 * limits (maxAngularSpeed, maxPenetration, maxJointTwist).
 */
import { readFileSync } from 'node:fs';
import { loadNodeEngineFor } from '../../server/node-engine.ts';
import type { Engine } from '../../shared/engine.ts';
import { type Genome, parseGenome } from '../../shared/genome.ts';
import { qconj, rotate } from '../../shared/geometry.ts';
import { STATE_STRIDE } from '../../shared/kernel.ts';
import { type EvaluationParams, evaluationParams, evaluationParamsSchema } from '../../shared/params.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { Simulation } from '../../shared/simulate.ts';

function audit(engine: Engine, genome: Genome, params: EvaluationParams) {
  const sim = new Simulation(engine, genome, params);
  const { gravity, dt, maxMotorForce } = params.sim;
  const limbs = sim.body.limbs;
  const s = sim.state;
  const energy = () => {
    let e = 0;
    limbs.forEach((_, i) => {
      const o = i * STATE_STRIDE;
      const { mass, inertia } = sim.masses[i];
      const w = rotate(qconj(sim.box(i).rotation), [s[o + 10], s[o + 11], s[o + 12]]); // angular velocity in the box's own (principal) frame
      e += 0.5 * mass * (s[o + 7] ** 2 + s[o + 8] ** 2 + s[o + 9] ** 2);
      e += 0.5 * (inertia[0] * w[0] ** 2 + inertia[1] * w[1] ** 2 + inertia[2] * w[2] ** 2);
      e += mass * gravity * s[o + 1];
    });
    return e;
  };
  const motorBound = () => {
    let work = 0;
    limbs.forEach((l, i) => {
      if (l.parent < 0) return;
      const o = i * STATE_STRIDE, p = l.parent * STATE_STRIDE;
      work += maxMotorForce * Math.hypot(s[o + 10] - s[p + 10], s[o + 11] - s[p + 11], s[o + 12] - s[p + 12]) * dt;
    });
    return work;
  };
  let e = energy(), gained = 0, over = 0, excess = 0, worst = 0, worstAt = 0, steps = 0;
  let spin = 0, deep = 0, twist = 0, swing = 0;
  for (;;) {
    const before = motorBound();
    if (!sim.step()) break;
    limbs.forEach((_, i) => (spin = Math.max(spin, Math.hypot(s[i * STATE_STRIDE + 10], s[i * STATE_STRIDE + 11], s[i * STATE_STRIDE + 12]))));
    if (sim.maxPenetration() > 0.02) deep++;
    twist = Math.max(twist, sim.jointError().twist);
    const next = energy();
    swing = Math.max(swing, Math.abs(next - e));
    const d = next - e - Math.max(before, motorBound());
    gained += Math.max(0, next - e);
    if (d > 1e-9) {
      over++;
      excess += d;
      if (d > worst) [worst, worstAt] = [d, sim.simSeconds];
    }
    e = next;
    steps++;
  }
  const r = sim.result();
  sim.dispose();
  const mass = sim.masses.reduce((a, m) => a + m.mass, 0);
  return {
      fitness: r.fitness,
      flags: r.flags,
      steps,
      massKg: +mass.toFixed(2),
      energyGainedJ: +gained.toFixed(1),
      largestStepChangeJ: +swing.toFixed(1),
      stepsAboveMotorBound: over,
      excessJ: +excess.toFixed(3),
      worstStepJ: +worst.toFixed(3),
      worstAtSeconds: +worstAt.toFixed(2),
      fastestSpinRadPerS: +spin.toFixed(1),
      guardSpin: params.sim.maxAngularSpeed,
      stepsOver2cmInside: +(deep / steps).toFixed(3),
      worstTwist: +twist.toFixed(3),
      guardTwist: params.sim.maxJointTwist ?? null,
  };
}

const args = process.argv.slice(2);
if (args[0] === '--random') {
  const n = Number(args[1] ?? 200);
  const params = evaluationParams({});
  const engine = await loadNodeEngineFor(params.sim);
  const rows = Array.from({ length: n }, (_, i) => audit(engine, randomGenome(Rng.from(4242, 0, i), engine.kernel).genome, params));
  const over = rows.filter((r) => r.stepsAboveMotorBound > 0);
  console.log(
    JSON.stringify({
      random: n,
      flaggedByGuards: rows.filter((r) => r.flags.length).length,
      aboveMotorBound: over.length,
      ofThemFlagged: over.filter((r) => r.flags.length).length,
      worstStepJ: over.map((r) => r.worstStepJ),
      over2cmInsideMedian: rows.map((r) => r.stepsOver2cmInside).sort((a, b) => a - b)[n >> 1],
    }),
  );
} else {
  const files = args.length ? args : ['tumbler', 'stepper', 'toppler', 'catapult'].map((f) => new URL(`../fixtures/${f}.json`, import.meta.url).pathname);
  for (const file of files) {
    const fx = JSON.parse(readFileSync(file, 'utf8'));
    const params = evaluationParamsSchema.parse(fx.evaluation);
    const engine = await loadNodeEngineFor(params.sim);
    console.log(JSON.stringify({ fixture: file.split('/').pop(), ...audit(engine, parseGenome(fx.genome), params) }));
  }
}
