/**
 * A creature's gait over time: the head's path and height against the
 * threshold, the highest box, and which boxes bear on the ground, sampled
 * while it is simulated again exactly as it was scored. What the summary
 * gait figures (shared/fitness.ts) average, spread out so a reader can tell
 * a walk from a lean, a topple or a slide (docs/RESULTS.md); and the gait
 * class (shared/gait.ts), from every scored step.
 */
import type { Engine } from '../shared/engine.ts';
import type { Genome } from '../shared/genome.ts';
import type { EvaluationParams } from '../shared/params.ts';
import type { LimbType } from '../shared/genome.ts';
import { type EvaluationResult, Simulation } from '../shared/simulate.ts';
import type { Vec3 } from '../shared/geometry.ts';
import { GaitAccumulator, type GaitStep, type GaitSummary, describeGait } from '../shared/gait.ts';

export interface TraceSample {
  /** Simulated seconds. */
  t: number;
  /** The head's position: x, height (Rapier's y), z. */
  head: [number, number, number];
  /** Head height over z0 (its height when scoring starts). */
  heightRatio: number;
  /** The threshold (1 − δ)·z0 (m): the head counts at or above it. */
  threshold: number;
  /** Whether T(z) counts the head now: height ≥ (1 − δ)·z0. */
  counted: boolean;
  /** The highest box, highest by the height of its centre (ties: the lower index). */
  highest: number;
  /** The boxes touching the ground now (the simulation's `touching`, what the fitness reads): index and type. */
  onGround: { index: number; type: LimbType }[];
  /** Ground contacts now: LIMB limbs, and whether the torso or head touch. */
  limbsOnGround: number;
  bodyOnGround: boolean;
  /** The head's ground speed since the previous sample, m/s. */
  speed: number;
}

export interface Trace {
  z0: number;
  /** Physics steps between samples, and that interval in seconds. */
  sampleSteps: number;
  sampleSeconds: number;
  /** The head counts only strictly above the threshold (the authors' world), else at or above it. */
  strictThreshold: boolean;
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
    /** The gait class and its figures (shared/gait.ts). */
    gait: GaitSummary;
    /** Warnings the engine gave while simulating it (ODE's messages, e.g. "LCP internal error"; Rapier gives none). */
    engineWarnings: number;
  };
  result: EvaluationResult;
}

/** The default sample interval in steps: every step, or every 10 ms at most (max(dt, 0.01 s), never longer than 10 ms when dt < 10 ms). */
export function defaultSampleSteps(dt: number): number {
  return Math.max(1, Math.floor(0.01 / dt + 1e-9));
}

/**
 * Replays the creature and samples it every `everySeconds` (rounded to whole
 * steps; default defaultSampleSteps), from the start of scoring to its last
 * step. The summary's figures come from every scored step.
 */
export function traceCreature(engine: Engine, genome: Genome, params: EvaluationParams, everySeconds?: number): Trace {
  const sim = new Simulation(engine, genome, params);
  try {
    const dt = params.sim.dt;
    const every = everySeconds === undefined ? defaultSampleSteps(dt) : Math.max(1, Math.round(everySeconds / dt));
    const types = sim.body.limbs.map((l) => l.type);
    const gait = GaitAccumulator.for(sim);
    const samples: TraceSample[] = [];
    let last: { head: Vec3; t: number } | null = null;
    const sample = (s: GaitStep) => {
      const head = sim.box(sim.headIndex).center;
      const t = sim.simSeconds;
      const z0 = gait.headStart;
      const onGround = s.ground.map((index) => ({ index, type: types[index] }));
      const limbsOnGround = onGround.filter((g) => g.type === 'LIMB').length;
      const bodyOnGround = limbsOnGround < onGround.length;
      const speed = last && t > last.t ? Math.hypot(head[0] - last.head[0], head[2] - last.head[2]) / (t - last.t) : 0;
      // counted exactly as the fitness counts it (a zero height is never counted: z0 > 0)
      samples.push({ t, head, heightRatio: head[1] / z0, threshold: gait.headThreshold, counted: s.counted, highest: s.highest, onGround, limbsOnGround, bodyOnGround, speed });
      last = { head, t };
    };
    let lastStep: GaitStep | null = null;
    let lastSampled = -1;
    do {
      const s = gait.observe(sim);
      if (s) {
        lastStep = s;
        if ((sim.stepIndex - sim.settleSteps) % every === 0) {
          sample(s);
          lastSampled = sim.stepIndex;
        }
      }
    } while (sim.step());
    if (lastStep && lastSampled !== sim.stepIndex) sample(lastStep); // always end on the last step
    const g = gait.summary();
    return { z0: gait.headStart, strictThreshold: params.fitness.strictThreshold === true, sampleSteps: every, sampleSeconds: every * dt, samples, summary: { airborne: g.airborne, torsoFlips: g.torsoFlips, gait: g, engineWarnings: sim.engineWarnings() }, result: sim.result() };
  } finally {
    sim.dispose();
  }
}

const pct = (x: number) => `${(100 * x).toFixed(0)}%`;

const LETTER: Record<LimbType, string> = { HEAD: 'H', TORSO: 'T', LIMB: 'L' };

/** The summary lines (the figures, then the gait class), then the trace as a fixed-width table, one line per sample. */
export function formatTrace(trace: Trace): string {
  const f = (x: number, w: number, d: number) => x.toFixed(d).padStart(w);
  const { airborne, torsoFlips } = trace.summary;
  const g = trace.result.gait;
  const above = trace.summary.gait.headCounted;
  // a preset's rules (footing, head on top, a step's motion) can refuse steps the head alone would count
  const scored = g.headAboveFraction === above ? '' : ` (${pct(g.headAboveFraction)} of the time scored, by the fitness's rules)`;
  const warned = trace.summary.engineWarnings ? `; the engine gave ${trace.summary.engineWarnings} warnings` : '';
  const lines = [
    `head above the threshold ${pct(above)} of the time${scored}; airborne ${pct(airborne)}; torso turned over ${torsoFlips} times; head travelled ${g.distance.toFixed(2)} m${warned}`,
    describeGait(trace.summary.gait),
    `z0 ${trace.z0.toFixed(3)} m; threshold ${(trace.samples[0]?.threshold ?? NaN).toFixed(3)} m; counted while height ${trace.strictThreshold ? '>' : '≥'} the threshold; a sample every ${trace.sampleSteps} steps (${+trace.sampleSeconds.toFixed(6)} s); top: the highest box; ground: boxes on the ground (H head, T torso, L limb)`,
    '     t      x  height      z  h/z0  counted  limbs  body  speed  top  ground',
  ];
  for (const s of trace.samples) {
    const ground = s.onGround.length ? s.onGround.map((x) => `${x.index}${LETTER[x.type]}`).join(',') : '-';
    lines.push(
      `${f(s.t, 6, 2)} ${f(s.head[0], 6, 2)} ${f(s.head[1], 7, 3)} ${f(s.head[2], 6, 2)} ${f(s.heightRatio, 5, 2)}  ${(s.counted ? 'yes' : 'no').padStart(7)} ${String(s.limbsOnGround).padStart(6)}  ${(s.bodyOnGround ? 'down' : 'up').padStart(4)} ${f(s.speed, 6, 2)} ${String(s.highest).padStart(4)}  ${ground}`,
    );
  }
  return lines.join('\n');
}
