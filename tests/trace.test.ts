/**
 * The gait trace (server/trace.ts, `./bin/upright trace`): the creature is
 * simulated exactly as scored, and its summary tells a stepper from a
 * toppler; the command checks the replay against the archive.
 */
import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import type { Engine } from '../shared/engine.ts';
import { evaluate } from '../shared/simulate.ts';
import { presetParams } from '../shared/evolution.ts';
import { Archive } from '../server/archive.ts';
import { defaultSampleSteps, formatTrace, traceCreature } from '../server/trace.ts';
import { engine } from './helpers/engine.ts';
import { tempDir } from './helpers/server.ts';
import { loadFixture } from './helpers/fixtures.ts';

let e: Engine;
beforeAll(async () => {
  e = await engine();
});

/** The fixture's trace, sampled every `every` s, after checking it replays the archived score. */
const traced = (name: string, every: number | undefined) => {
  const { fx, genome, params } = loadFixture(name);
  const t = traceCreature(e, genome, params, every);
  expect(t.result.fitness).toBe(fx.archivedFitness);
  return t;
};

describe('traceCreature', () => {
  it('replays the creature bit for bit and samples it from the start of scoring to its last step', () => {
    const { fx, genome, params } = loadFixture('stepper');
    const t = traceCreature(e, genome, params, 0.5);
    expect(t.result).toEqual(evaluate(e, genome, params));
    expect(t.result.fitness).toBe(fx.archivedFitness);
    const { settleSeconds, dt } = params.sim;
    expect(t.samples[0].t).toBeCloseTo(settleSeconds, 9);
    expect(t.samples[0].heightRatio).toBe(1);
    expect(t.samples.at(-1)!.t).toBeCloseTo(t.result.steps * dt, 9);
    // 12.5 s from 0.1 s in half seconds: 0.1, 0.6, …, 12.1, and the last step
    expect(t.samples).toHaveLength(Math.floor((t.result.simSeconds - settleSeconds) / 0.5 + 1e-9) + 2);
    // counted samples agree with the threshold they report
    for (const s of t.samples) expect(s.counted).toBe(s.head[1] >= (1 - params.fitness.delta) * t.z0);
  });

  it("tells the stepper from the toppler: the stepper's head stays counted and it stands on its limbs; the toppler lies down", () => {
    const s = traced('stepper', 0.1);
    const t = traced('toppler', 0.1);
    expect(s.samples.every((x) => x.counted)).toBe(true);
    expect(s.summary.airborne).toBeLessThan(0.5); // it hops, but is on the ground most of the time
    expect(s.summary.torsoFlips).toBe(0);
    expect(t.summary.torsoFlips).toBe(0);
    const late = (x: typeof t) => x.samples.filter((p) => p.t > 6);
    expect(late(t).every((p) => !p.counted && p.bodyOnGround)).toBe(true); // down, and staying down
    expect(late(s).filter((p) => p.bodyOnGround).length).toBeLessThan(late(s).length / 2);
    const text = formatTrace(s);
    expect(text.split('\n')).toHaveLength(s.samples.length + 4);
    expect(text).toMatch(/^head above the threshold 100% of the time; airborne \d+%; torso turned over 0 times; head travelled 8\.\d\d m\ngait: crawler — head the highest box 0% of the time; /);
  });

  it("says how much of the head's time above the threshold the fitness scored, when the preset's rules refuse some of it", () => {
    const t = traced('sitter', 0.5); // paper-b-capped-two-feet: a step counts only on at most two limbs
    const above = t.summary.gait.headCounted;
    const scored = t.result.gait.headAboveFraction;
    expect(above).toBeGreaterThan(scored + 0.5); // 100% above, 28% scored (docs/RESULTS.md, change 7)
    const pct = (x: number) => `${(100 * x).toFixed(0)}%`;
    expect(formatTrace(t).split('\n')[0]).toBe(
      `head above the threshold ${pct(above)} of the time (${pct(scored)} of the time scored, by the fitness's rules); airborne ${pct(t.summary.airborne)}; torso turned over ${t.summary.torsoFlips} times; head travelled ${t.result.gait.distance.toFixed(2)} m`,
    );
  });

  it('samples every step by default (10 ms at most), each with the threshold, the highest box and the boxes on the ground', () => {
    const { params } = loadFixture('stepper');
    const t = traced('stepper', undefined);
    const { dt, settleSeconds } = params.sim;
    expect(dt).toBe(0.01);
    expect(t.sampleSteps).toBe(1);
    expect(t.samples).toHaveLength(t.result.steps - Math.round(settleSeconds / dt) + 1);
    expect(defaultSampleSteps(0.001)).toBe(10);
    expect(defaultSampleSteps(1 / 240)).toBe(2); // 8.3 ms: never longer than 10 ms
    expect(defaultSampleSteps(1 / 60)).toBe(1);
    const threshold = (1 - params.fitness.delta) * t.z0;
    let sawTop = 0;
    for (const s of t.samples) {
      expect(s.threshold).toBe(threshold);
      expect(s.onGround.filter((g) => g.type === 'LIMB')).toHaveLength(s.limbsOnGround);
      expect(s.bodyOnGround).toBe(s.onGround.some((g) => g.type !== 'LIMB'));
      expect(s.onGround.map((g) => g.index)).toEqual([...s.onGround.map((g) => g.index)].sort((a, b) => a - b));
      expect(Number.isInteger(s.highest)).toBe(true);
      if (s.highest === 1) sawTop++;
    }
    // the summary's figures come from every scored step: its head share agrees with the fitness's
    expect(t.summary.gait.headCounted).toBe(t.result.gait.headAboveFraction);
    expect(t.summary.gait.scoredSteps).toBe(t.samples.length - 1);
    expect(t.summary.gait.headHighest).toBeCloseTo(sawTop / t.samples.length, 2);
    expect(t.summary.gait.distance).toBeCloseTo(t.result.gait.distance, 12);
  });

  it('tells a tumbler: airborne most of the time, turning over again and again, its head counted whenever it bounds high', () => {
    const t = traced('tumbler', 0.1);
    expect(t.summary.airborne).toBeGreaterThan(0.7);
    expect(t.summary.torsoFlips).toBeGreaterThanOrEqual(10);
    expect(t.result.gait.headAboveFraction).toBeGreaterThan(0.5);
  });

  it("tells a hopper from the tumbler: as much in the air, but its torso never turns over", () => {
    const t = traced('hopper', 1);
    expect(t.summary.airborne).toBeGreaterThan(0.7);
    expect(t.summary.torsoFlips).toBe(0);
    expect(t.result.gait.headAboveFraction).toBeGreaterThan(0.5);
    expect(t.result.gait.distance).toBeGreaterThan(30);
  });
});

describe('gait classes of the fixtures (shared/gait.ts)', () => {
  // what each fixture gets under the rules fixed before looking at them
  const classOf = (name: string) => traced(name, 1).summary.gait;

  it('the stepper is a crawler: on two limbs 64% of the grounded steps, but its head is almost never the highest box', () => {
    const g = classOf('stepper');
    expect(g).toMatchObject({ class: 'crawler', torsoFlips: 0, headCounted: 1, pair: [11, 12] });
    expect(g.headHighest).toBeLessThan(0.01);
    expect(g.limbsOnly).toBeGreaterThan(0.8);
    expect(g.carried).toBeLessThan(0.8);
    expect(g.bodyDown).toBeLessThan(0.5);
    expect(g.distance / g.bodyLength).toBeGreaterThan(10);
  });

  it('the toppler is a toppler: its head below the threshold for the last quarter', () => {
    const g = classOf('toppler');
    expect(g).toMatchObject({ class: 'toppler', lastQuarterBelow: true, endsBelow: true, torsoFlips: 0 });
    expect(g.bodyDown).toBeGreaterThan(0.8);
  });

  it('the tumbler is a tumbler (19 turns), and so is the unguarded catapult (11)', () => {
    expect(classOf('tumbler')).toMatchObject({ class: 'tumbler', torsoFlips: 19 });
    expect(classOf('catapult')).toMatchObject({ class: 'tumbler', torsoFlips: 11 });
  });

  it('the hopper is a hopper: in the air 86% of the time, head on top, torso never turned over', () => {
    const g = classOf('hopper');
    expect(g).toMatchObject({ class: 'hopper', torsoFlips: 0 });
    expect(g.airborne).toBeGreaterThan(0.8);
    expect(g.headHighest).toBeGreaterThan(0.9);
    expect(g.carried).toBeLessThan(0.8);
  });
});

describe('upright trace', () => {
  const BIN = join(__dirname, '../bin/upright');
  const run = (args: string[]) => {
    const r = spawnSync(BIN, ['trace', ...args], { encoding: 'utf8', timeout: 60_000 });
    return { code: r.status, out: r.stdout, err: r.stderr };
  };
  const tmp = tempDir('upright-trace-');
  let db: string;
  let id: number;
  beforeAll(() => {
    db = join(tmp.dir, 'a.db');
    const { fx, genome } = loadFixture('stepper');
    const a = Archive.open(db);
    try {
      const runId = a.createRun({ preset: 'paper-b', seed: 1, params: presetParams('paper-b') }).id;
      const r = evaluate(e, genome, loadFixture('stepper').params);
      expect(r.fitness).toBe(fx.archivedFitness);
      id = a.insertCreature({
        runId, generation: 10, index: 0, genome, fitness: r.fitness, area: r.area, damage: r.damage, steps: r.steps, simSeconds: r.simSeconds,
        limbs: r.limbs, gait: r.gait, flags: r.flags, notes: r.notes, parentA: null, parentB: null, operator: 'random', elite: false, geneShareA: null, tries: 1,
      });
    } finally {
      a.close();
    }
    return () => tmp.remove();
  });

  it('prints the summary and the samples, and says the replay matches the archive', () => {
    const r = run([String(id), '--db', db, '--every', '2']);
    expect(r.err).toBe('');
    expect(r.code).toBe(0);
    expect(r.out).toMatch(/replays its archived score exactly/);
    expect(r.out).toMatch(/head travelled 8\.\d\d m/);
    expect(r.out).toMatch(/^gait: crawler — /m);
    expect(r.out).toMatch(/a sample every 200 steps \(2 s\)/);
    const j = JSON.parse(run([String(id), '--db', db, '--json']).out);
    expect(j.replayed).toBe(j.fitness);
    // by default every step (dt = 10 ms): 12.5 s from 0.1 s, both ends included
    expect(j.sampleSteps).toBe(1);
    expect(j.samples).toHaveLength(1241);
    expect(j.summary).toMatchObject({ torsoFlips: 0, gait: { class: 'crawler', torsoFlips: 0, pair: [11, 12] } });
    const s = j.samples[600];
    expect(Object.keys(s).sort()).toEqual(['bodyOnGround', 'counted', 'head', 'heightRatio', 'highest', 'limbsOnGround', 'onGround', 'speed', 't', 'threshold'].sort());
    expect(s.t).toBeCloseTo(6.1, 9);
    expect(s.threshold).toBeCloseTo(0.8 * j.z0, 12);
    for (const g of j.samples.flatMap((x: { onGround: unknown[] }) => x.onGround)) expect(['HEAD', 'TORSO', 'LIMB']).toContain(g.type);
    expect(run([String(id), '--db', db, '--json', '--every', '0.5']).out).toMatch(/"sampleSteps":50,/);
  });

  it('--set replays the creature under changed parameters, a what-if scored as evaluate() scores it, and says so', () => {
    const { fx, genome, params } = loadFixture('stepper');
    const whatIf = evaluate(e, genome, { ...params, sim: { ...params.sim, dt: 0.005 } });
    const r = run([String(id), '--db', db, '--every', '2', '--set', 'sim.dt=0.005']);
    expect(r.err).toBe('');
    expect(r.code).toBe(0); // not a mismatch: nothing was claimed to replay
    expect(whatIf.fitness).not.toBe(fx.archivedFitness);
    expect(r.out.split('\n')[0]).toBe(`creature ${id} (run 1, generation 10): fitness ${fx.archivedFitness}; with sim.dt=0.005 it scores ${whatIf.fitness} (a what-if: not the archived score)`);
    expect(r.out).toMatch(/a sample every 400 steps \(2 s\)/);
    const j = JSON.parse(run([String(id), '--db', db, '--json', '--set', 'sim.dt=0.005']).out);
    expect(j.settings).toEqual(['sim.dt=0.005']);
    expect(j.replayed).toBe(whatIf.fitness);
    expect(j.fitness).toBe(fx.archivedFitness);
    expect(JSON.parse(run([String(id), '--db', db, '--json', '--every', '2']).out).settings).toBeUndefined();
  });

  it("prints a creature's flags and notes, which say why its score is 0 or cut short", () => {
    const r = run([String(id), '--db', db, '--every', '2', '--set', 'sim.maxLinearSpeed=0.5']); // the speed guard at a walking pace
    expect(r.code).toBe(0);
    const lines = r.out.split('\n');
    expect(lines[0]).toMatch(/with sim\.maxLinearSpeed=0\.5 it scores 0 \(a what-if/);
    expect(lines[1]).toBe('flagged: runaway-speed');
    expect(lines[2]).toMatch(/^note: limb \d+ reached 0\.\d m\/s, [\d.]+ rad\/s at step \d+$/);
    expect(lines[3]).toMatch(/^head above the threshold /);
    expect(run([String(id), '--db', db, '--every', '2']).out.split('\n')[1]).toMatch(/^head above the threshold /); // none when it has neither
  });

  it('rejects an unknown creature and a bad interval with a message', () => {
    for (const [args, msg] of [
      [['999', '--db', db], /no creature 999/],
      [[String(id), '--db', db, '--every', '0'], /--every must be/],
      [[String(id), '--db', db, '--every', 'x'], /--every must be/],
      [[], /trace takes one CREATURE_ID/],
      [[String(id), '--db', db, '--set', 'population=3'], /--set population=3: only sim\.\* and fitness\.\* parameters/],
      [[String(id), '--db', db, '--set', 'sim.dt=7'], /invalid parameters: sim\.dt: /],
      [[String(id), '--db', db, '--set', 'sim.nothing=1'], /no parameter "sim\.nothing"/],
    ] as const) {
      const r = run([...args]);
      expect(r.code).toBe(2);
      expect(r.err).toMatch(msg);
    }
  });
});
