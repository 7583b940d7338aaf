/**
 * The creature pictures' films (client/common/film.ts), in Node: the poses
 * are the replay's own states (the first at step 0, the last at the end,
 * evenly spread between), and the framing holds every box of every pose.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import { FRAMES, filmCreature, frameFilm } from '../client/common/film.ts';
import { project } from '../client/common/sketch.ts';
import type { Engine } from '../shared/engine.ts';
import { evaluationParamsFor, presetParams } from '../shared/evolution.ts';
import { STATE_STRIDE } from '../shared/kernel.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { Replay } from '../client/viewer/replay.ts';
import { engine as nodeEngine } from './helpers/engine.ts';
import { loadFixture } from './helpers/fixtures.ts';

let engine: Engine;
beforeAll(async () => {
  engine = await nodeEngine();
});

/** The states at the given steps, as the viewer's Replay lands on them (seeking; the last step also scores the end). */
function statesAt(genome: Parameters<typeof filmCreature>[1], params: Parameters<typeof filmCreature>[2], steps: number[]): Float64Array[] {
  const r = new Replay(engine, genome, params);
  try {
    return steps.map((s) => (r.seek(s), r.sim.state.slice()));
  } finally {
    r.dispose();
  }
}

describe('creature films', () => {
  it('keep FRAMES of the replay\'s own states, from step 0 to the end', async () => {
    const params = evaluationParamsFor(presetParams('quick'), 1);
    const genome = randomGenome(Rng.from(5, 10), engine.kernel).genome;
    const film = await filmCreature(engine, genome, params);
    expect(film.poses).toHaveLength(FRAMES);
    const total = Math.round((params.fitness.baseSeconds + params.fitness.perGenerationSeconds) / params.sim.dt);
    const steps = Array.from({ length: FRAMES }, (_, k) => Math.round((k * total) / (FRAMES - 1)));
    const expected = statesAt(genome, params, steps);
    for (let k = 0; k < FRAMES; k++) expect(Array.from(film.poses[k]), `frame ${k} (step ${steps[k]})`).toEqual(Array.from(expected[k]));
    expect(film.seconds).toBeCloseTo(total * params.sim.dt, 9);
    expect(film.limbs.map((l) => l.type)).toContain('HEAD');
    expect(film.limbs[film.head].type).toBe('HEAD');
  });

  it('are framed so that every box of every pose is in the picture', async () => {
    const { genome, params } = loadFixture('hopper');
    const film = await filmCreature(engine, genome, params);
    for (const [w, h] of [[96, 64], [64, 96]]) {
      const { focus, scale } = frameFilm(film, w, h);
      const c = project(focus);
      for (const pose of film.poses) {
        for (let i = 0; i < film.limbs.length; i++) {
          const o = i * STATE_STRIDE;
          const p = project([pose[o], pose[o + 1], pose[o + 2]]);
          const r = Math.hypot(...film.limbs[i].half);
          const x = w / 2 + (p.u - c.u) * scale;
          const y = h / 2 - (p.v - c.v) * scale;
          expect(x - r * scale, `${w}×${h} limb ${i}`).toBeGreaterThanOrEqual(-0.5);
          expect(x + r * scale).toBeLessThanOrEqual(w + 0.5);
          expect(y - r * scale).toBeGreaterThanOrEqual(-0.5);
          expect(y + r * scale).toBeLessThanOrEqual(h + 0.5);
        }
      }
    }
  });
});
