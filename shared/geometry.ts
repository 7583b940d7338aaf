/**
 * Small vector, quaternion and box helpers. Only + − × ÷ and sqrt, which
 * IEEE 754 fixes to the bit in every JS engine; anything transcendental goes
 * through the C kernel (kernel.ts).
 */
export type Vec3 = [number, number, number];
/** Quaternion as x, y, z, w (Rapier's order). */
export type Quat = [number, number, number, number];

export const add = (a: Vec3, b: Vec3): Vec3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const scale = (a: Vec3, s: number): Vec3 => [a[0] * s, a[1] * s, a[2] * s];
export const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a: Vec3, b: Vec3): Vec3 => [
  a[1] * b[2] - a[2] * b[1],
  a[2] * b[0] - a[0] * b[2],
  a[0] * b[1] - a[1] * b[0],
];
export const norm = (a: Vec3): number => Math.sqrt(dot(a, a));
export function normalize(a: Vec3): Vec3 {
  const n = norm(a);
  return n > 0 ? scale(a, 1 / n) : [0, 0, 0];
}

export const QUAT_IDENTITY: Quat = [0, 0, 0, 1];

export function qmul(a: Quat, b: Quat): Quat {
  return [
    a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
    a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
    a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
    a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
  ];
}
export const qconj = (q: Quat): Quat => [-q[0], -q[1], -q[2], q[3]];
export function qnormalize(q: Quat): Quat {
  const n = Math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
}

/** q v q*. */
export function rotate(q: Quat, v: Vec3): Vec3 {
  const [x, y, z, w] = q;
  const tx = 2 * (y * v[2] - z * v[1]);
  const ty = 2 * (z * v[0] - x * v[2]);
  const tz = 2 * (x * v[1] - y * v[0]);
  return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx)];
}

/** The shortest rotation taking unit vector a onto unit vector b (a ≠ −b). */
export function quatFromTo(a: Vec3, b: Vec3): Quat {
  const c = cross(a, b);
  const d = dot(a, b);
  if (d < -0.999999) {
    // opposite: turn half a circle about any axis perpendicular to a
    const axis = normalize(Math.abs(a[0]) < 0.9 ? cross(a, [1, 0, 0]) : cross(a, [0, 1, 0]));
    return [axis[0], axis[1], axis[2], 0];
  }
  return qnormalize([c[0], c[1], c[2], 1 + d]);
}

/** Rows of the rotation matrix of q. */
export function quatToMatrix(q: Quat): [Vec3, Vec3, Vec3] {
  const [x, y, z, w] = q;
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
  ];
}

/** An oriented box: centre, rotation, half extents. */
export interface Box {
  readonly center: Vec3;
  readonly rotation: Quat;
  readonly half: Vec3;
}

/** Lowest y of a box. */
export function boxBottom(b: Box): number {
  const m = quatToMatrix(b.rotation);
  const r = m[1]; // world y of the box's local axes
  return b.center[1] - (Math.abs(r[0]) * b.half[0] + Math.abs(r[1]) * b.half[1] + Math.abs(r[2]) * b.half[2]);
}

/**
 * Penetration depth of two oriented boxes by the separating-axis test: 0 when
 * they are apart (or just touch), otherwise the smallest overlap over the 15
 * candidate axes.
 */
export function boxPenetration(a: Box, b: Box): number {
  const ma = quatToMatrix(a.rotation);
  const mb = quatToMatrix(b.rotation);
  // columns = local axes in world
  const A: Vec3[] = [0, 1, 2].map((i) => [ma[0][i], ma[1][i], ma[2][i]] as Vec3);
  const B: Vec3[] = [0, 1, 2].map((i) => [mb[0][i], mb[1][i], mb[2][i]] as Vec3);
  const t = sub(b.center, a.center);
  let best = Infinity;
  const test = (axis: Vec3): boolean => {
    const len2 = dot(axis, axis);
    if (len2 < 1e-12) return true; // parallel edges: covered by face axes
    const inv = 1 / Math.sqrt(len2);
    const n: Vec3 = [axis[0] * inv, axis[1] * inv, axis[2] * inv];
    const ra = a.half[0] * Math.abs(dot(A[0], n)) + a.half[1] * Math.abs(dot(A[1], n)) + a.half[2] * Math.abs(dot(A[2], n));
    const rb = b.half[0] * Math.abs(dot(B[0], n)) + b.half[1] * Math.abs(dot(B[1], n)) + b.half[2] * Math.abs(dot(B[2], n));
    const overlap = ra + rb - Math.abs(dot(t, n));
    if (overlap <= 0) return false;
    if (overlap < best) best = overlap;
    return true;
  };
  for (let i = 0; i < 3; i++) if (!test(A[i])) return 0;
  for (let i = 0; i < 3; i++) if (!test(B[i])) return 0;
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) if (!test(cross(A[i], B[j]))) return 0;
  return best;
}

/** Scratch for boxPenetrationAt: the two boxes' axes (columns, 3 × 3 each), the centre offset, the half extents. */
const SAT = new Float64Array(27);
const A_ = 0, B_ = 9, T_ = 18, HA = 21, HB = 24;

/** The overlap of the two boxes in SAT along axis (x, y, z): Infinity when the axis is degenerate (skipped). */
function satOverlap(x: number, y: number, z: number): number {
  const P = SAT;
  const len2 = x * x + y * y + z * z;
  if (len2 < 1e-12) return Infinity; // parallel edges: covered by face axes
  const inv = 1 / Math.sqrt(len2);
  const n0 = x * inv, n1 = y * inv, n2 = z * inv;
  const ra =
    P[HA] * Math.abs(P[A_] * n0 + P[A_ + 1] * n1 + P[A_ + 2] * n2) +
    P[HA + 1] * Math.abs(P[A_ + 3] * n0 + P[A_ + 4] * n1 + P[A_ + 5] * n2) +
    P[HA + 2] * Math.abs(P[A_ + 6] * n0 + P[A_ + 7] * n1 + P[A_ + 8] * n2);
  const rb =
    P[HB] * Math.abs(P[B_] * n0 + P[B_ + 1] * n1 + P[B_ + 2] * n2) +
    P[HB + 1] * Math.abs(P[B_ + 3] * n0 + P[B_ + 4] * n1 + P[B_ + 5] * n2) +
    P[HB + 2] * Math.abs(P[B_ + 6] * n0 + P[B_ + 7] * n1 + P[B_ + 8] * n2);
  return ra + rb - Math.abs(P[T_] * n0 + P[T_ + 1] * n1 + P[T_ + 2] * n2);
}

/** Writes the columns of q's rotation matrix (quatToMatrix's rows, transposed) into SAT at o. */
function satAxes(s: ArrayLike<number>, q: number, o: number): void {
  const x = s[q], y = s[q + 1], z = s[q + 2], w = s[q + 3];
  const P = SAT;
  P[o] = 1 - 2 * (y * y + z * z);
  P[o + 1] = 2 * (x * y + z * w);
  P[o + 2] = 2 * (x * z - y * w);
  P[o + 3] = 2 * (x * y - z * w);
  P[o + 4] = 1 - 2 * (x * x + z * z);
  P[o + 5] = 2 * (y * z + x * w);
  P[o + 6] = 2 * (x * z + y * w);
  P[o + 7] = 2 * (y * z - x * w);
  P[o + 8] = 1 - 2 * (x * x + y * y);
}

/**
 * boxPenetration() of two boxes whose centres and rotations sit in a flat
 * state array (centre x y z at oa / ob, rotation x y z w right after), without
 * allocating: the same arithmetic in the same order, hence the same bits
 * (tests/geometry.test.ts). For the simulation's interpenetration guard.
 */
export function boxPenetrationAt(s: ArrayLike<number>, oa: number, ha: Vec3, ob: number, hb: Vec3): number {
  const P = SAT;
  satAxes(s, oa + 3, A_);
  satAxes(s, ob + 3, B_);
  P[T_] = s[ob] - s[oa];
  P[T_ + 1] = s[ob + 1] - s[oa + 1];
  P[T_ + 2] = s[ob + 2] - s[oa + 2];
  P[HA] = ha[0];
  P[HA + 1] = ha[1];
  P[HA + 2] = ha[2];
  P[HB] = hb[0];
  P[HB + 1] = hb[1];
  P[HB + 2] = hb[2];
  let best = Infinity;
  for (let i = 0; i < 2; i++) {
    const o = i === 0 ? A_ : B_;
    for (let k = 0; k < 3; k++) {
      const overlap = satOverlap(P[o + 3 * k], P[o + 3 * k + 1], P[o + 3 * k + 2]);
      if (overlap <= 0) return 0;
      if (overlap < best) best = overlap;
    }
  }
  for (let i = 0; i < 3; i++) {
    const a0 = P[A_ + 3 * i], a1 = P[A_ + 3 * i + 1], a2 = P[A_ + 3 * i + 2];
    for (let j = 0; j < 3; j++) {
      const b0 = P[B_ + 3 * j], b1 = P[B_ + 3 * j + 1], b2 = P[B_ + 3 * j + 2];
      const overlap = satOverlap(a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0);
      if (overlap <= 0) return 0;
      if (overlap < best) best = overlap;
    }
  }
  return best;
}
