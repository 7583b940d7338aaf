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
import { formatTrace, traceCreature } from '../server/trace.ts';
import { engine } from './helpers/engine.ts';
import { tempDir } from './helpers/server.ts';
import { loadFixture } from './helpers/fixtures.ts';

let e: Engine;
beforeAll(async () => {
  e = await engine();
});

/** The fixture's trace, sampled every `every` s, after checking it replays the archived score. */
const traced = (name: string, every: number) => {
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
    expect(text.split('\n')).toHaveLength(s.samples.length + 3);
    expect(text).toMatch(/^head above the threshold 100% of the time; airborne \d+%; torso turned over 0 times; head travelled 8\.\d\d m/);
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
    const j = JSON.parse(run([String(id), '--db', db, '--json']).out);
    expect(j.replayed).toBe(j.fitness);
    expect(j.samples.length).toBeGreaterThan(20);
  });

  it('rejects an unknown creature and a bad interval with a message', () => {
    for (const [args, msg] of [
      [['999', '--db', db], /no creature 999/],
      [[String(id), '--db', db, '--every', '0'], /--every must be/],
      [[String(id), '--db', db, '--every', 'x'], /--every must be/],
      [[], /trace takes one CREATURE_ID/],
    ] as const) {
      const r = run([...args]);
      expect(r.code).toBe(2);
      expect(r.err).toMatch(msg);
    }
  });
});
