import { describe, expect, it } from 'vitest';
import { type Box, type Quat, type Vec3, boxPenetration, boxPenetrationAt, qnormalize } from '../shared/geometry.ts';
import { Rng } from '../shared/rng.ts';
import { bits } from './helpers/engine.ts';

/** A box as the simulation's state holds it: centre then rotation, at offset o of a flat array. */
function put(s: Float64Array, o: number, b: Box): void {
  s.set(b.center, o);
  s.set(b.rotation, o + 3);
}

describe('boxPenetrationAt', () => {
  it('gives boxPenetration() to the bit, overlapping or apart, turned or axis-aligned', () => {
    const rng = Rng.from(42);
    const u = (a: number, b: number) => a + (b - a) * rng.next();
    const quat = (): Quat => (rng.next() < 0.2 ? [0, 0, 0, 1] : qnormalize([u(-1, 1), u(-1, 1), u(-1, 1), u(-1, 1)]));
    const box = (): Box => ({
      center: [u(-0.3, 0.3), u(-0.3, 0.3), u(-0.3, 0.3)] as Vec3,
      rotation: quat(),
      half: [u(0.01, 0.3), u(0.01, 0.3), u(0.01, 0.3)] as Vec3,
    });
    const s = new Float64Array(2 * 13 + 5);
    let overlapping = 0;
    for (let k = 0; k < 5000; k++) {
      const a = box();
      const b = k % 10 === 0 ? { ...a, center: [a.center[0] + 0.01, a.center[1], a.center[2]] as Vec3 } : box();
      const oa = 2, ob = 18;
      put(s, oa, a);
      put(s, ob, b);
      const want = boxPenetration(a, b);
      if (want > 0) overlapping++;
      expect(bits(boxPenetrationAt(s, oa, a.half, ob, b.half)), `pair ${k}`).toEqual(bits(want));
    }
    expect(overlapping).toBeGreaterThan(1000);
  });
});
