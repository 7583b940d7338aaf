/**
 * A creature's evaluation as a few stills: its replay (the same Simulation
 * the workers ran) stepped to the end in short slices that leave the page
 * responsive, keeping FRAMES poses evenly spread over it. Drawn with
 * ./sketch.ts in one fixed framing that holds every pose, so that the
 * pictures show how far and how it moved: the start faint under the end,
 * the head's path between them, and the frames in turn on hover.
 */
import type { Engine } from '../../shared/engine.ts';
import type { Genome } from '../../shared/genome.ts';
import { STATE_STRIDE } from '../../shared/kernel.ts';
import type { EvaluationParams } from '../../shared/params.ts';
import { Simulation } from '../../shared/simulate.ts';
import { type SketchLimb, drawSketch, project, sketchCentre, sketchExtent } from './sketch.ts';

export const FRAMES = 16;
/** Wall time of one slice of stepping (ms). */
const SLICE_MS = 10;

export interface Film {
  readonly limbs: readonly SketchLimb[];
  /** FRAMES poses (fewer if a guard ended the evaluation early), the first at step 0 and the last at the end. */
  readonly poses: readonly Float64Array[];
  /** The head's limb index, for its path. */
  readonly head: number;
  readonly seconds: number;
}

const nextTask = () => new Promise<void>((r) => setTimeout(r, 0));

/** Replays the creature to its end, keeping FRAMES poses. Throws InvalidBodyError for a body that cannot be simulated. */
export async function filmCreature(engine: Engine, genome: Genome, params: EvaluationParams, signal?: AbortSignal): Promise<Film> {
  const sim = new Simulation(engine, genome, params);
  try {
    const total = sim.totalSteps;
    const at = Array.from({ length: FRAMES }, (_, k) => Math.round((k * total) / (FRAMES - 1)));
    const poses: Float64Array[] = [sim.state.slice()];
    let next = 1;
    let more = true;
    while (more) {
      if (signal?.aborted) throw new DOMException('aborted', 'AbortError');
      const start = performance.now();
      while (more && performance.now() - start < SLICE_MS) {
        for (let i = 0; i < 16 && (more = sim.step()); i++) {
          while (next < FRAMES - 1 && sim.stepIndex >= at[next]) {
            poses.push(sim.state.slice());
            next++;
          }
        }
      }
      if (more) await nextTask();
    }
    poses.push(sim.state.slice());
    const limbs = sim.body.limbs.map((l) => ({ type: l.type, half: l.half }));
    return { limbs, poses, head: sim.headIndex, seconds: sim.simSeconds };
  } finally {
    sim.dispose();
  }
}

export interface Framing {
  readonly focus: [number, number, number];
  readonly scale: number;
}

/** One framing for every pose of the film, in a width × height picture. */
export function frameFilm(film: Film, width: number, height: number): Framing {
  let lo = [Infinity, Infinity];
  let hi = [-Infinity, -Infinity];
  let reach = 0;
  for (const pose of film.poses) {
    const c = sketchCentre(film.limbs, pose);
    const p = project(c);
    lo = [Math.min(lo[0], p.u), Math.min(lo[1], p.v)];
    hi = [Math.max(hi[0], p.u), Math.max(hi[1], p.v)];
    reach = Math.max(reach, sketchExtent(film.limbs, pose, c));
  }
  const spanU = hi[0] - lo[0] + 2 * reach;
  const spanV = hi[1] - lo[1] + 2 * reach;
  const scale = 0.92 * Math.min(width / Math.max(spanU, 0.2), height / Math.max(spanV, 0.2));
  // the focus is the world point drawn at the centre: the middle of the centres' path, in screen terms
  const mid = film.poses.map((pose) => sketchCentre(film.limbs, pose));
  const focus = mid.reduce((a, c) => [a[0] + c[0] / mid.length, a[1] + c[1] / mid.length, a[2] + c[2] / mid.length], [0, 0, 0] as [number, number, number]);
  const f = project(focus);
  // shift the focus so that the path's box is centred (along the screen axes, at the focus's depth)
  const du = (lo[0] + hi[0]) / 2 - f.u;
  const dv = (lo[1] + hi[1]) / 2 - f.v;
  return { focus: shiftOnScreen(focus, du, dv), scale };
}

/** A world point that projects du, dv away from p on screen (moved within the screen plane). */
function shiftOnScreen(p: [number, number, number], du: number, dv: number): [number, number, number] {
  const r = project([1, 0, 0]);
  const u = project([0, 1, 0]);
  const w = project([0, 0, 1]);
  // screen axes in world terms: RIGHT = (r.u, u.u, w.u), UP = (r.v, u.v, w.v)
  return [p[0] + du * r.u + dv * r.v, p[1] + du * u.u + dv * u.v, p[2] + du * w.u + dv * w.v];
}

/**
 * Draws frame k of the film (the last by default) on ctx: with `ghost`, the
 * first pose faintly beneath it and the head's path over the frames so far.
 */
export function drawFilmFrame(ctx: CanvasRenderingContext2D, width: number, height: number, film: Film, framing: Framing, k = film.poses.length - 1, ghost = true): void {
  drawSketch(ctx, width, height, film.limbs, film.poses[k], { ...framing, ghost: ghost && k > 0 ? film.poses[0] : undefined });
  if (!ghost) return;
  const c = project(framing.focus);
  ctx.strokeStyle = 'rgba(192, 0, 192, 0.8)';
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  for (let j = 0; j <= k; j++) {
    const o = film.head * STATE_STRIDE;
    const p = project([film.poses[j][o], film.poses[j][o + 1], film.poses[j][o + 2]]);
    ctx.lineTo(width / 2 + (p.u - c.u) * framing.scale, height / 2 - (p.v - c.v) * framing.scale);
  }
  ctx.stroke();
}
