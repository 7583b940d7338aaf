/**
 * A creature's gait over time: the head's path and height against the
 * threshold, and which limbs bear on the ground, sampled while it is
 * simulated again exactly as it was scored. What the summary gait figures
 * (shared/fitness.ts) average, spread out so a reader can tell a walk from
 * a lean, a topple or a slide (docs/RESULTS.md).
 */
import type { Engine } from '../shared/engine.ts';
import type { Genome } from '../shared/genome.ts';
import type { EvaluationParams } from '../shared/params.ts';
import { type EvaluationResult, Simulation } from '../shared/simulate.ts';
import { headThreshold } from '../shared/fitness.ts';
import { type Vec3, qconj, rotate } from '../shared/geometry.ts';

export interface TraceSample {
  /** Simulated seconds. */
  t: number;
  /** The head's position: x, height (Rapier's y), z. */
  head: [number, number, number];
  /** Head height over z0 (its height when scoring starts). */
  heightRatio: number;
  /** Whether T(z) counts the head now: height ≥ (1 − δ)·z0. */
  counted: boolean;
  /** Ground contacts now: LIMB limbs, and whether the torso or head touch. */
  limbsOnGround: number;
  bodyOnGround: boolean;
  /** The head's ground speed since the previous sample, m/s. */
  speed: number;
}

export interface Trace {
  z0: number;
  samples: TraceSample[];
  /** Over every scored step, not only the samples. */
  summary: {
    /** Share of steps with nothing on the ground. */
    airborne: number;
    /**
     * How often the torso (the root limb) turned over: changes between its starting up axis pointing
     * up (world-up component above 0.5) and down (below −0.5). A walker or a toppler does not flip; a tumbler does.
     */
    torsoFlips: number;
  };
  result: EvaluationResult;
}

export function traceCreature(engine: Engine, genome: Genome, params: EvaluationParams, everySeconds: number): Trace {
  const sim = new Simulation(engine, genome, params);
  try {
    const every = Math.max(1, Math.round(everySeconds / params.sim.dt));
    const types = sim.body.limbs.map((l) => l.type);
    const headAt = () => sim.box(sim.headIndex).center;
    const samples: TraceSample[] = [];
    let z0 = NaN;
    let last: Vec3 | null = null;
    let scored = 0, airborne = 0, flips = 0;
    let up: Vec3 = [0, 1, 0]; // the torso's starting up axis, in its own frame
    let upright = true;
    const sample = () => {
      const head = headAt();
      let limbsOnGround = 0;
      let bodyOnGround = false;
      sim.touching.forEach((on, i) => {
        if (!on) return;
        if (types[i] === 'LIMB') limbsOnGround++;
        else bodyOnGround = true;
      });
      const ratio = head[1] / z0;
      const speed = last ? Math.hypot(head[0] - last[0], head[2] - last[2]) / (every * params.sim.dt) : 0;
      // counted exactly as the fitness counts it (a zero height is never counted: z0 > 0)
      const counted = headThreshold(head[1], z0, params.fitness.delta) > 0;
      samples.push({ t: sim.simSeconds, head, heightRatio: ratio, counted, limbsOnGround, bodyOnGround, speed });
      last = head;
    };
    do {
      if (sim.stepIndex > sim.settleSteps) {
        scored++;
        if (sim.touching.every((on) => !on)) airborne++;
        const height = rotate(sim.box(0).rotation, up)[1];
        if (upright ? height < -0.5 : height > 0.5) {
          flips++;
          upright = !upright;
        }
      }
      if (sim.stepIndex === sim.settleSteps) {
        z0 = headAt()[1];
        up = rotate(qconj(sim.box(0).rotation), [0, 1, 0]);
        sample();
      } else if (sim.stepIndex > sim.settleSteps && (sim.stepIndex - sim.settleSteps) % every === 0) sample();
    } while (sim.step());
    if (sim.stepIndex > sim.settleSteps && (sim.stepIndex - sim.settleSteps) % every !== 0) sample(); // always end on the last step
    const summary = { airborne: scored ? airborne / scored : 0, torsoFlips: flips };
    return { z0, samples, summary, result: sim.result() };
  } finally {
    sim.dispose();
  }
}

const pct = (x: number) => `${(100 * x).toFixed(0)}%`;

/** A summary line, then the trace as a fixed-width table, one line per sample. */
export function formatTrace(trace: Trace): string {
  const f = (x: number, w: number, d: number) => x.toFixed(d).padStart(w);
  const { airborne, torsoFlips } = trace.summary;
  const g = trace.result.gait;
  const lines = [
    `head above the threshold ${pct(g.headAboveFraction)} of the time; airborne ${pct(airborne)}; torso turned over ${torsoFlips} times; head travelled ${g.distance.toFixed(2)} m`,
    `z0 ${trace.z0.toFixed(3)} m; counted while height ≥ the threshold`, '     t      x  height      z  h/z0  counted  limbs  body  speed'];
  for (const s of trace.samples) {
    lines.push(
      `${f(s.t, 6, 2)} ${f(s.head[0], 6, 2)} ${f(s.head[1], 7, 3)} ${f(s.head[2], 6, 2)} ${f(s.heightRatio, 5, 2)}  ${(s.counted ? 'yes' : 'no').padStart(7)} ${String(s.limbsOnGround).padStart(6)}  ${(s.bodyOnGround ? 'down' : 'up').padStart(4)} ${f(s.speed, 6, 2)}`,
    );
  }
  return lines.join('\n');
}
