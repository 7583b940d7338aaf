/**
 * A creature drawn with the 2D canvas, no WebGL: each box's three faces that
 * face the viewer, flat-shaded, in an orthographic view from the same side
 * and height as the 3D viewer's camera, over a ground with a metre grid.
 * The viewer falls back to it where WebGL is missing (headless browsers,
 * locked-down machines), and the dashboard and gallery draw their small
 * pictures of creatures with it.
 *
 * It draws the poses it is given (the simulation's state: STATE_STRIDE
 * numbers per limb, Rapier's axes, y up) and holds no simulation.
 */
import type { LimbType } from '../../shared/genome.ts';
import { STATE_STRIDE } from '../../shared/kernel.ts';

type V3 = readonly [number, number, number];

/** What a drawing needs of a limb. */
export interface SketchLimb {
  readonly type: LimbType;
  readonly half: V3;
}

/** The viewer's colours: head magenta, torso white, limbs green. */
export const SKETCH_COLOURS: Record<LimbType, readonly [number, number, number]> = { HEAD: [255, 0, 255], TORSO: [255, 255, 255], LIMB: [33, 184, 74] };
export const SKETCH_SKY = '#cfdbe8';
const GROUND = '#f1efe9';
const GRID = 'rgba(80, 80, 80, 0.22)';
const EDGE = 'rgba(43, 43, 43, 0.6)';

// The view: from where the 3D viewer's camera starts (offset 1.5, 0.9, 1.9 from the creature).
const BACK = unit([1.5, 0.9, 1.9]); // towards the viewer
const RIGHT = unit(cross([0, 1, 0], BACK));
const UP = cross(BACK, RIGHT);
const LIGHT = unit([0.45, 1, 0.3]);

function unit(v: V3): V3 {
  const n = Math.hypot(v[0], v[1], v[2]);
  return [v[0] / n, v[1] / n, v[2] / n];
}
function cross(a: V3, b: V3): V3 {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}
const dot = (a: V3, b: V3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

/** v rotated by the unit quaternion (x, y, z, w). */
function rotate(qx: number, qy: number, qz: number, qw: number, v: V3): V3 {
  // t = 2 q × v; v + w t + q × t
  const tx = 2 * (qy * v[2] - qz * v[1]);
  const ty = 2 * (qz * v[0] - qx * v[2]);
  const tz = 2 * (qx * v[1] - qy * v[0]);
  return [v[0] + qw * tx + (qy * tz - qz * ty), v[1] + qw * ty + (qz * tx - qx * tz), v[2] + qw * tz + (qx * ty - qy * tx)];
}

/** Where a world point lands: screen right and up (m), and depth towards the viewer. */
export function project(p: V3): { u: number; v: number; depth: number } {
  return { u: dot(p, RIGHT), v: dot(p, UP), depth: dot(p, BACK) };
}

/** Mass-weighted centre of the boxes (one density), as the 3D camera follows it. */
export function sketchCentre(limbs: readonly SketchLimb[], state: ArrayLike<number>): [number, number, number] {
  let m = 0;
  const c: [number, number, number] = [0, 0, 0];
  for (let i = 0; i < limbs.length; i++) {
    const w = limbs[i].half[0] * limbs[i].half[1] * limbs[i].half[2];
    for (let k = 0; k < 3; k++) c[k] += state[i * STATE_STRIDE + k] * w;
    m += w;
  }
  return m > 0 ? [c[0] / m, c[1] / m, c[2] / m] : c;
}

/** The extent (m, on screen) of the boxes around a point: how far to zoom out to hold the whole creature. */
export function sketchExtent(limbs: readonly SketchLimb[], state: ArrayLike<number>, around: V3): number {
  let r = 0;
  const c = project(around);
  for (let i = 0; i < limbs.length; i++) {
    const o = i * STATE_STRIDE;
    const p = project([state[o], state[o + 1], state[o + 2]]);
    const h = limbs[i].half;
    r = Math.max(r, Math.hypot(p.u - c.u, p.v - c.v) + Math.hypot(h[0], h[1], h[2]));
  }
  return r;
}

export interface SketchFrame {
  /** The world point drawn at the canvas's centre. */
  readonly focus: V3;
  /** Pixels per metre. */
  readonly scale: number;
  /** Per limb, how dark its damage makes it (0 … 1); absent: none. */
  readonly shade?: readonly number[];
  /** Per limb, 1 when it touches the ground: marked under it. */
  readonly touching?: ArrayLike<number>;
  /** Another pose of the same creature (e.g. its start), drawn faintly beneath this one. */
  readonly ghost?: ArrayLike<number>;
}

/**
 * Draws the creature in `state` on ctx, over width × height CSS pixels (the
 * caller has set the context's transform for its device pixel ratio).
 */
export function drawSketch(ctx: CanvasRenderingContext2D, width: number, height: number, limbs: readonly SketchLimb[], state: ArrayLike<number>, f: SketchFrame): void {
  const c = project(f.focus);
  const X = (u: number) => width / 2 + (u - c.u) * f.scale;
  const Y = (v: number) => height / 2 - (v - c.v) * f.scale;
  ctx.fillStyle = SKETCH_SKY;
  ctx.fillRect(0, 0, width, height);

  // the ground: y = 0 seen from above at an angle, a parallelogram of grid lines a metre apart
  const reach = Math.max(width, height) / f.scale;
  const gx = Math.round(f.focus[0]);
  const gz = Math.round(f.focus[2]);
  const n = Math.min(60, Math.ceil(reach) + 2);
  const at = (x: number, z: number) => project([x, 0, z]);
  ctx.fillStyle = GROUND;
  ctx.beginPath();
  for (const [x, z] of [[gx - n, gz - n], [gx + n, gz - n], [gx + n, gz + n], [gx - n, gz + n]]) {
    const p = at(x, z);
    ctx.lineTo(X(p.u), Y(p.v));
  }
  ctx.closePath();
  ctx.fill();
  ctx.strokeStyle = GRID;
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let k = -n; k <= n; k++) {
    for (const [a, b] of [[at(gx + k, gz - n), at(gx + k, gz + n)], [at(gx - n, gz + k), at(gx + n, gz + k)]]) {
      ctx.moveTo(X(a.u), Y(a.v));
      ctx.lineTo(X(b.u), Y(b.v));
    }
  }
  ctx.stroke();

  if (f.ghost) {
    ctx.save();
    ctx.globalAlpha = 0.3;
    drawBoxes(ctx, X, Y, limbs, f.ghost, {}, false);
    ctx.restore();
  }
  drawBoxes(ctx, X, Y, limbs, state, f, true);
}

/** The boxes far to near (with their shadows straight down first, when `shadows`). */
function drawBoxes(
  ctx: CanvasRenderingContext2D,
  X: (u: number) => number,
  Y: (v: number) => number,
  limbs: readonly SketchLimb[],
  state: ArrayLike<number>,
  f: Pick<SketchFrame, 'shade' | 'touching'> & { scale?: number },
  shadows: boolean,
): void {
  const boxes = limbs.map((l, i) => {
    const o = i * STATE_STRIDE;
    const q = [state[o + 3], state[o + 4], state[o + 5], state[o + 6]] as const;
    const p: V3 = [state[o], state[o + 1], state[o + 2]];
    const axes = ([[1, 0, 0], [0, 1, 0], [0, 0, 1]] as V3[]).map((a) => rotate(q[0], q[1], q[2], q[3], a));
    const corner = (sx: number, sy: number, sz: number): V3 => [
      p[0] + sx * l.half[0] * axes[0][0] + sy * l.half[1] * axes[1][0] + sz * l.half[2] * axes[2][0],
      p[1] + sx * l.half[0] * axes[0][1] + sy * l.half[1] * axes[1][1] + sz * l.half[2] * axes[2][1],
      p[2] + sx * l.half[0] * axes[0][2] + sy * l.half[1] * axes[1][2] + sz * l.half[2] * axes[2][2],
    ];
    return { i, l, p, axes, corner, depth: project(p).depth };
  });
  ctx.fillStyle = 'rgba(60, 60, 60, 0.18)';
  for (const b of shadows ? boxes : []) {
    const pts = [-1, 1].flatMap((sx) => [-1, 1].flatMap((sy) => [-1, 1].map((sz) => b.corner(sx, sy, sz)))).map((q) => project([q[0], 0, q[2]]));
    const hull = convexHull(pts.map((q) => [X(q.u), Y(q.v)] as [number, number]));
    ctx.beginPath();
    for (const [x, y] of hull) ctx.lineTo(x, y);
    ctx.closePath();
    ctx.fill();
  }
  boxes.sort((a, b) => a.depth - b.depth);
  ctx.strokeStyle = EDGE;
  ctx.lineJoin = 'round';
  for (const b of boxes) {
    const base = SKETCH_COLOURS[b.l.type];
    const dark = 1 - Math.max(0, Math.min(0.85, f.shade?.[b.i] ?? 0));
    for (let axis = 0; axis < 3; axis++) {
      for (const s of [-1, 1]) {
        const normal: V3 = [s * b.axes[axis][0], s * b.axes[axis][1], s * b.axes[axis][2]];
        if (dot(normal, BACK) <= 0) continue; // faces away
        const light = 0.62 + 0.38 * Math.max(0, dot(normal, LIGHT));
        const [a1, a2] = [(axis + 1) % 3, (axis + 2) % 3];
        const quad = [[-1, -1], [1, -1], [1, 1], [-1, 1]].map(([x, y]) => {
          const sv = [0, 0, 0];
          sv[axis] = s;
          sv[a1] = x;
          sv[a2] = y;
          const q = project(b.corner(sv[0], sv[1], sv[2]));
          return [X(q.u), Y(q.v)] as const;
        });
        const k = light * dark;
        ctx.fillStyle = `rgb(${Math.round(base[0] * k)}, ${Math.round(base[1] * k)}, ${Math.round(base[2] * k)})`;
        ctx.beginPath();
        for (const [x, y] of quad) ctx.lineTo(x, y);
        ctx.closePath();
        ctx.fill();
        ctx.lineWidth = 0.8;
        ctx.stroke();
      }
    }
    if (f.touching?.[b.i] === 1) {
      const g = project([b.p[0], 0, b.p[2]]);
      ctx.fillStyle = 'rgba(255, 59, 31, 0.75)';
      ctx.beginPath();
      ctx.arc(X(g.u), Y(g.v), Math.max(2, 0.03 * (f.scale ?? 0)), 0, 2 * Math.PI);
      ctx.fill();
    }
  }
}

/** The convex hull of points (Andrew's monotone chain), counter-clockwise. */
function convexHull(points: [number, number][]): [number, number][] {
  const p = [...points].sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  if (p.length < 3) return p;
  const turn = (o: number[], a: number[], b: number[]) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lower: [number, number][] = [];
  for (const q of p) {
    while (lower.length >= 2 && turn(lower[lower.length - 2], lower[lower.length - 1], q) <= 0) lower.pop();
    lower.push(q);
  }
  const upper: [number, number][] = [];
  for (const q of p.reverse()) {
    while (upper.length >= 2 && turn(upper[upper.length - 2], upper[upper.length - 1], q) <= 0) upper.pop();
    upper.push(q);
  }
  return [...lower.slice(0, -1), ...upper.slice(0, -1)];
}
