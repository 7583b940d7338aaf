/**
 * The viewer's logic that needs no browser, run in Node: the replay lands on
 * exact states (scrubbing, restarting, playing in uneven chunks all give the
 * evaluate() bits), routes, the −0-safe score comparison, and the loading
 * errors' messages.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import type { Engine } from '../shared/engine.ts';
import { evaluationParamsFor, presetParams } from '../shared/evolution.ts';
import type { Genome } from '../shared/genome.ts';
import { encodeLinkFragment } from '../shared/links.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { evaluate } from '../shared/simulate.ts';
import { Replay } from '../client/viewer/replay.ts';
import { Player } from '../client/viewer/player.ts';
import { archivedLink, creatureApiUrl, parseRoute, selfContainedLink } from '../client/viewer/routes.ts';
import { compareScores, sameBits } from '../client/viewer/verify.ts';
import { loadSource } from '../client/viewer/source.ts';
import { bits, engine as nodeEngine } from './helpers/engine.ts';
import { loadFixture } from './helpers/fixtures.ts';
import { traceCreature } from '../server/trace.ts';

const params = evaluationParamsFor(presetParams('quick'), 0);
let engine: Engine;
let genome: Genome;

beforeAll(async () => {
  engine = await nodeEngine();
  genome = randomGenome(Rng.from(5, 10), engine.kernel).genome;
});

const score = (r: { fitness: number; area: number; damage: number; damageByLimb: readonly number[]; gait: unknown }) =>
  bits({ fitness: r.fitness, area: r.area, damage: r.damage, damageByLimb: r.damageByLimb, gait: r.gait });

describe('Replay', () => {
  it('gives the bits of evaluate(), however it is stepped, scrubbed or restarted', () => {
    const expected = evaluate(engine, genome, params);
    const r = new Replay(engine, genome, params);
    try {
      expect(score(r.finish())).toEqual(score(expected));
      expect(r.finished).toBe(true);

      // scrub back, play on in uneven chunks
      r.seek(57);
      expect(r.step).toBe(57);
      expect(r.finished).toBe(false);
      for (const n of [1, 7, 30, 3, 100, 1000]) r.advance(n);
      expect(score(r.result())).toEqual(score(expected));

      // seek to the end lands on the finished evaluation
      r.seek(10);
      r.seek(r.totalSteps);
      expect(r.finished).toBe(true);
      expect(score(r.result())).toEqual(score(expected));

      r.restart();
      expect(r.step).toBe(0);
      expect(score(r.finish())).toEqual(score(expected));
    } finally {
      r.dispose();
    }
  });

  it('a scrubbed state is the state an uninterrupted replay passes', () => {
    const a = new Replay(engine, genome, params);
    const b = new Replay(engine, genome, params);
    try {
      a.seek(150);
      const pose = Array.from(a.sim.state);
      b.advance(150);
      expect(bits(Array.from(b.sim.state))).toEqual(bits(pose));
      a.seek(20);
      a.seek(150);
      expect(bits(Array.from(a.sim.state))).toEqual(bits(pose));
    } finally {
      a.dispose();
      b.dispose();
    }
  });

  it('records contacts and head height, and z0 is the fitness z0', () => {
    const r = new Replay(engine, genome, params);
    try {
      r.finish();
      const head = r.sim.headIndex;
      expect(r.z0).toBe(r.headHeight[r.settleSteps]);
      expect(r.threshold).toBe((1 - params.fitness.delta) * r.z0!);
      // the trace's mean head height over z0 is the gait figure
      let sum = 0;
      for (let s = r.settleSteps + 1; s <= r.totalSteps; s++) sum += r.headHeight[s];
      expect(sum / (r.totalSteps - r.settleSteps) / r.z0!).toBeCloseTo(r.result().gait.meanHeadHeightRatio, 12);
      const touched = new Set<number>();
      for (let s = r.settleSteps + 1; s <= r.totalSteps; s++) for (let i = 0; i < r.limbs; i++) if (r.contacts[s * r.limbs + i]) touched.add(i);
      expect(touched.size).toBe(r.result().gait.limbsTouched);
      expect(head).toBeGreaterThanOrEqual(0);
    } finally {
      r.dispose();
    }
  });
});

describe('Replay gait class', () => {
  it("is the trace's, however the replay was scrubbed, and complete only once every state was passed", () => {
    const { genome: stepper, params: p } = loadFixture('stepper');
    const expected = traceCreature(engine, stepper, p, 1).summary.gait;
    const r = new Replay(engine, stepper, p);
    try {
      r.advance(400);
      expect(r.complete).toBe(false);
      expect(r.gaitSummary().scoredSteps).toBe(400 - r.settleSteps);
      r.seek(100); // back: re-simulates, the states already fed are not fed again
      r.advance(50);
      r.seek(r.totalSteps);
      expect(r.complete).toBe(true);
      expect(r.gaitSummary()).toEqual(expected);
      expect(expected.class).toBe('crawler');
      r.restart();
      expect(r.complete).toBe(true);
      expect(r.gaitSummary()).toEqual(expected);
    } finally {
      r.dispose();
    }
  });
});

describe('Player', () => {
  it('speed only changes how many fixed steps run per frame; max and seeking step in slices between frames', () => {
    const expected = evaluate(engine, genome, params);
    const r = new Replay(engine, genome, params);
    // the slice clock moves 10 ms per read, so a 30 ms slice runs a few 8-step chunks
    let clock = 0;
    const tasks: (() => void)[] = [];
    const p = new Player(r, () => {}, () => (clock += 10), (fn) => tasks.push(fn));
    const runTask = () => tasks.shift()!();
    try {
      p.play();
      p.frame(0);
      p.frame(1000 / 60);
      expect(r.step).toBe(1); // 16.7 ms at 1× owes one 10 ms step, with 6.7 ms carried
      p.frame(2000 / 60);
      expect(r.step).toBe(3);
      p.setSpeed(16);
      p.frame(3000 / 60);
      expect(r.step).toBe(3 + 26);
      p.setSpeed(0.25);
      for (let i = 4; i < 30; i++) p.frame((i * 1000) / 60);
      expect(tasks).toHaveLength(0); // fixed speeds step in frames only

      p.setSpeed('max');
      expect(tasks).toHaveLength(1);
      const before = r.step;
      runTask();
      expect(r.step - before).toBeGreaterThan(0);
      expect(r.step - before).toBeLessThan(50);
      expect(tasks).toHaveLength(1); // the next slice is queued, once
      p.frame(31000 / 60);
      expect(tasks).toHaveLength(1);
      while (r.step < 100) runTask();

      void p.seek(40);
      let slices = 0;
      while (p.seeking) {
        runTask();
        slices++;
      }
      expect(slices).toBeGreaterThan(1); // a seek is sliced, not one long freeze
      expect(r.step).toBe(40);
      expect(p.playing).toBe(true);
      while (!r.finished) runTask();
      p.frame(32000 / 60);
      expect(p.playing).toBe(false);
      expect(tasks).toHaveLength(0);
      expect(score(r.result())).toEqual(score(expected));
    } finally {
      r.dispose();
    }
  });

  it('restart plays from the start, also after the end (it once waited there, paused)', () => {
    const r = new Replay(engine, genome, params);
    const tasks: (() => void)[] = [];
    const p = new Player(r, () => {}, () => 0, (fn) => tasks.push(fn));
    try {
      p.play();
      p.finish();
      p.frame(0);
      expect(r.finished).toBe(true);
      expect(p.playing).toBe(false);
      p.restart();
      expect(r.step).toBe(0);
      expect(p.playing).toBe(true);
      p.frame(1000 / 60);
      p.frame(2000 / 60);
      expect(r.step).toBeGreaterThan(0);
      // mid-way, paused: restart goes back to the start and plays too
      p.pause();
      p.restart();
      expect(r.step).toBe(0);
      expect(p.playing).toBe(true);
    } finally {
      r.dispose();
    }
  });
});

describe('routes', () => {
  const loc = (pathname: string, search = '', hash = '') => ({ pathname, search, hash });
  it('reads archived paths, query strings and fragments', () => {
    expect(parseRoute(loc('/c/3/41'))).toEqual({ kind: 'archived', runId: 3, creatureId: 41, style: 'path' });
    expect(parseRoute(loc('/mount/c/3/41/'))).toEqual({ kind: 'archived', runId: 3, creatureId: 41, style: 'path' });
    expect(parseRoute(loc('/viewer.html', '?run=3&creature=41'))).toEqual({ kind: 'archived', runId: 3, creatureId: 41, style: 'query' });
    expect(parseRoute(loc('/c/x/viewer.html'))).toEqual({ kind: 'none' });
    expect(parseRoute(loc('/c/3/41', '', '#v=1&c=AA'))).toEqual({ kind: 'link', fragment: 'v=1&c=AA' });
    expect(parseRoute(loc('/c/3/abc')).kind).toBe('bad');
    expect(parseRoute(loc('/viewer.html', '?creature=-1')).kind).toBe('bad');
    expect(parseRoute(loc('/viewer.html')).kind).toBe('none');
  });
  it('makes links relative to the document base', () => {
    expect(archivedLink('http://h:1/', 3, 41, 'path')).toBe('http://h:1/c/3/41');
    expect(archivedLink('http://h:1/a/viewer.html', 3, 41, 'query')).toBe('http://h:1/a/viewer.html?run=3&creature=41');
    expect(creatureApiUrl('http://h:1/', 41)).toBe('http://h:1/api/creatures/41');
    const p = { genome, evaluation: params, score: 1 };
    expect(selfContainedLink('file:///x/y/viewer.html', p)).toBe(`file:///x/y/viewer.html#${encodeLinkFragment(p)}`);
  });
});

describe('score comparison', () => {
  it('is to the bit, with −0 read as JSON reads it', () => {
    expect(sameBits(0.1 + 0.2, 0.30000000000000004)).toBe(true);
    expect(sameBits(0.3, 0.1 + 0.2)).toBe(false);
    expect(sameBits(0, -0)).toBe(true); // the recorded −0 arrived through JSON as 0
    const r = { fitness: 1.5, area: 2, damage: 0.25 };
    expect(compareScores({ fitness: 1.5, area: 2, damage: 0.25 }, r).verdict).toBe('verified');
    expect(compareScores({ fitness: 1.5, area: 2, damage: 0.2500000000000001 }, r).verdict).toBe('mismatch');
    expect(compareScores({ fitness: 1.5 }, r).verdict).toBe('verified');
    expect(compareScores(null, r).verdict).toBe('replayed');
  });
});

describe('loading', () => {
  const reply = (status: number, body: unknown) => async () => ({
    ok: status >= 200 && status < 300,
    status,
    statusText: status === 404 ? 'Not Found' : 'Bad',
    json: async () => body,
  });
  it('says what is wrong', async () => {
    const archived = { kind: 'archived', runId: 1, creatureId: 9, style: 'path' } as const;
    await expect(loadSource(archived, 'http://h/', reply(404, { error: 'no creature 9' }))).rejects.toThrow(/^no creature 9$/);
    await expect(loadSource(archived, 'http://h/', reply(500, { error: 'disk on fire' }))).rejects.toThrow(/500.*disk on fire/);
    await expect(loadSource(archived, 'http://h/', reply(200, { id: 9 }))).rejects.toThrow(/invalid creature 9/);
    await expect(loadSource(archived, 'http://h/', () => Promise.reject(new Error('refused')))).rejects.toThrow(/cannot reach the server/);
    await expect(loadSource({ kind: 'link', fragment: 'v=1&c=!!' }, 'http://h/')).rejects.toThrow(/^bad link: .*base64url/);
    await expect(loadSource({ kind: 'none' }, 'http://h/')).rejects.toThrow(/no creature to show/);
  });
});
