/**
 * The ODE oracle (wasm/oracle, server/oracle.ts, docs/oracle.md): it builds,
 * ODE's soft contact holds a box where its spring says, the C fitness equals
 * the TypeScript FitnessAccumulator on the oracle's own frames (which checks
 * both), random authors'-world creatures run without blow-ups, and bad input
 * is exit code 2. Skipped only when ODE's headers or a C compiler are absent;
 * .ci/run installs them.
 */
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { FitnessAccumulator, type Frame } from '../shared/fitness.ts';
import { type EvaluationParams, scheduleFor } from '../shared/params.ts';
import { worldEvaluationParams, worldPriors } from '../shared/worlds.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { type PhenotypeExport, phenotypeOf } from '../server/phenotype.ts';
import { type OracleOutput, FITNESS_EXTENSIONS, ensureOracleBuilt, oracleEvaluate, oracleUnavailable, runOracle } from '../server/oracle.ts';

const unavailable = oracleUnavailable();
if (unavailable) console.warn(`tests/oracle.test.ts skipped: ${unavailable}`);
const BIN = join(__dirname, '../bin/upright');
const tmp = mkdtempSync(join(tmpdir(), 'upright-oracle-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

const authors = (generation = 0, fitness = {}) => worldEvaluationParams('authors', { generation, fitness });

/** A phenotype of one box and no joints, built by hand: the settle test needs nothing else. */
function singleBox(size: [number, number, number], mass: number, seconds: number): PhenotypeExport {
  const params = authors();
  const [x, y, z] = size;
  const schedule = { ...scheduleFor(params.fitness, 0), seconds };
  return {
    format: 'upright-phenotype/1',
    params,
    schedule,
    steps: Math.round(seconds / params.sim.dt),
    settleSteps: 100,
    dropHeight: 0.01,
    up: [0, 1, 0],
    head: 0,
    boxes: [
      {
        type: 'HEAD',
        size,
        mass,
        inertia: [(mass * (y * y + z * z)) / 12, (mass * (x * x + z * z)) / 12, (mass * (x * x + y * y)) / 12],
        position: [0, y / 2, 0],
        rotation: [0, 0, 0, 1],
        parent: -1,
        anchorParent: [0, 0, 0],
        anchorChild: [0, 0, 0],
        axis: [1, 0, 0],
        limits: [0, 0],
      },
    ],
    brain: { nLimbs: 1, parent: [-1], axis: [1, 0, 0], q0rel: [0, 0, 0, 1], fn: [2], threshold: [0], connStart: [0], connCount: [0], connSrc: [], connWeight: [], jointNeuron: [-1] },
  };
}

async function randomPhenotypes(seed: number, count: number, params: EvaluationParams): Promise<PhenotypeExport[]> {
  const kernel = await loadNodeKernel();
  return Array.from({ length: count }, (_, i) => phenotypeOf(randomGenome(Rng.from(seed, i), kernel, worldPriors('authors')).genome, params, kernel));
}

const close = (a: number, b: number, rel = 1e-9) => Math.abs(a - b) <= rel * Math.max(Math.abs(a), Math.abs(b), 1e-12);

describe.skipIf(unavailable !== null)('the ODE oracle', () => {
  it('builds', () => {
    const bin = ensureOracleBuilt();
    expect(spawnSync(bin, ['--help']).status).toBe(2); // usage
  });

  it("holds a dropped box at the depth of ODE's soft contact", async () => {
    // A contact row is J v' = ERP·d/h − CFM·λ: at rest each contact pushes λ = k·d with
    // k = ERP/(h·CFM) = 1500 N/m, and a box lying flat has 4 (its bottom corners), so it
    // sinks d = m·g / (4k). Overdamped (c = (1 − ERP)/CFM per contact), it settles in well
    // under a second; after 3 s the centre is within 1e-9 m of that (measured: 2e-15).
    const { gravity, dt } = authors().sim;
    const k = 0.015 / (dt * 0.01);
    for (const [size, mass] of [
      [[1, 1, 1], 1],
      [[2, 0.5, 1.2], (2 + 0.5 + 1.2) / 3],
    ] as const) {
      const r = await runOracle(singleBox([...size], mass, 3), ['--contacts', '4']);
      expect(r.flags).toEqual([]);
      const sink = (mass * gravity) / (4 * k);
      expect(Math.abs((r.head[1] as number) - (size[1] / 2 - sink))).toBeLessThan(1e-9);
    }
  });

  it('scores both fitness variants as the TypeScript FitnessAccumulator does on its own frames', async () => {
    // Generation 60: a smaller θ, kept 7.5 s long, and no limb exempt, so that there is damage to
    // score (random creatures in ODE mostly damage only their two feet); one case with the code's
    // all-axes angular test. Seeds chosen so that both variants see damage.
    const damaging = { perGenerationSeconds: 0, exemptLimbs: 0 };
    const cases: [EvaluationParams, number][] = [
      [authors(0), 100],
      [authors(60, damaging), 105],
      [authors(60, { ...damaging, authorsAngularDamage: 'all-axes' }), 106],
    ];
    let damaged = 0;
    for (const [params, seed] of cases) {
      const [ph] = await randomPhenotypes(seed, 1, params);
      const trace = join(tmp, `trace-${seed}.jsonl`);
      const out: OracleOutput = await runOracle(ph, ['--trace', trace]);
      expect(out.flags).toEqual([]);
      const frames = readFileSync(trace, 'utf8').trim().split('\n').map((l) => JSON.parse(l) as Frame & { step: number });
      expect(frames[0].step).toBe(ph.settleSteps);
      expect(frames.at(-1)!.step).toBe(ph.steps);
      const masses = ph.boxes.map((b) => ({ type: b.type, mass: b.mass, inertia: b.inertia as [number, number, number] }));
      for (const [variant, c] of [['paper', out.paper], ['authors-code', out.authorsCode]] as const) {
        const acc = new FitnessAccumulator(masses, ph.schedule, { ...params.fitness, variant }, params.sim.dt);
        acc.prime(frames[0]);
        for (const f of frames.slice(1)) acc.step(f);
        const ts = acc.result();
        expect(close(ts.fitness, c.fitness), `${variant} fitness ${ts.fitness} vs ${c.fitness}`).toBe(true);
        expect(close(ts.area, c.area)).toBe(true);
        expect(close(ts.damage, c.damage)).toBe(true);
        ts.damageByLimb.forEach((d, i) => expect(close(d, c.damageByLimb[i]), `${variant} limb ${i}`).toBe(true));
        expect(ts.z0).toBe(out.z0);
        if (c.damage > 0) damaged++;
      }
    }
    expect(damaged).toBeGreaterThanOrEqual(3); // the damage terms were exercised, not only 0 = 0
  });

  it("runs random authors'-world creatures without blow-ups, with finite scores", async () => {
    const kernel = await loadNodeKernel();
    const genomes = Array.from({ length: 4 }, (_, i) => randomGenome(Rng.from(7, i), kernel, worldPriors('authors')).genome);
    const results = await oracleEvaluate(genomes, authors(), { kernel });
    expect(results).toHaveLength(4);
    for (const r of results) {
      expect(r.flags).toEqual([]);
      expect(r.steps).toBe(7500);
      for (const v of [r.fitness, r.paper.fitness, r.authorsCode.fitness, r.paper.damage, r.authorsCode.damage, r.z0]) expect(Number.isFinite(v)).toBe(true);
      expect(r.fitness).toBe(r.paper.fitness); // the authors' world scores with the printed variant by default
    }
  });

  it("parts the hinges' CFM and ERP from the contacts': equal values change no bit, rigid hinges stretch less", async () => {
    const [ph] = await randomPhenotypes(7, 1, authors());
    const json = JSON.stringify(ph);
    const run = (args: string[], trace: string) => runOracle(json, [...args, '--trace', join(tmp, trace)]);
    const stretch = (trace: string) =>
      Math.max(...readFileSync(join(tmp, trace), 'utf8').trim().split('\n').map((l) => Math.max(...(JSON.parse(l) as { stretch: number[] }).stretch)));
    const byDefault = await run([], 'h-default.jsonl');
    expect(await run(['--joint-cfm', '0.01', '--joint-erp', '0.015'], 'h-equal.jsonl')).toEqual(byDefault);
    expect(readFileSync(join(tmp, 'h-equal.jsonl'), 'utf8')).toBe(readFileSync(join(tmp, 'h-default.jsonl'), 'utf8'));
    const rigid = await run(['--joint-cfm', '1e-10', '--joint-erp', '0.2'], 'h-rigid.jsonl');
    expect(rigid.flags).toEqual([]);
    // ODE's authors' hinges are springs of 1500 N/m: loaded by a creature, they stretch millimetres;
    // rigid ones (CFM 1e-10) a thousand times less
    const soft = stretch('h-default.jsonl');
    expect(soft).toBeGreaterThan(1e-3);
    expect(stretch('h-rigid.jsonl')).toBeLessThan(soft / 100);
    // each frame carries every box's position; the head's is the frame's head
    const first = JSON.parse(readFileSync(join(tmp, 'h-default.jsonl'), 'utf8').split('\n')[0]) as { position: number[]; head: number[]; stretch: number[] };
    expect(first.position).toHaveLength(3 * ph.boxes.length);
    expect(first.position.slice(3 * ph.head, 3 * ph.head + 3)).toEqual(first.head);
    expect(first.stretch[0]).toBe(0); // the root has no hinge
    const bin = ensureOracleBuilt();
    expect(spawnSync(bin, ['--joint-erp', '2', '-'], { input: json, encoding: 'utf8' }).stderr).toMatch(/--joint-erp must be in \[0, 1\]/);
    expect(spawnSync(bin, ['--joint-cfm', '-1', '-'], { input: json, encoding: 'utf8' }).status).toBe(2);
  });

  it('refuses fitness rules its C fitness does not implement, naming them', async () => {
    const kernel = await loadNodeKernel();
    const genome = randomGenome(Rng.from(7, 0), kernel, worldPriors('authors')).genome;
    const p = authors();
    await expect(oracleEvaluate([genome], { ...p, fitness: { ...p.fitness, footing: 'limbs' } }, { kernel })).rejects.toThrow(/does not implement fitness\.footing/);
    await expect(oracleEvaluate([genome], { ...p, fitness: { ...p.fitness, mustEndUpright: true } }, { kernel })).rejects.toThrow(/fitness\.mustEndUpright/);
    await expect(oracleEvaluate([genome], { ...p, fitness: { ...p.fitness, headOnTop: true } }, { kernel })).rejects.toThrow(/fitness\.headOnTop/);
    await expect(oracleEvaluate([genome], { ...p, fitness: { ...p.fitness, capHeight: true } }, { kernel })).rejects.toThrow(/fitness\.capHeight/);
    // the list comes from the parameter table: our extensions, and nothing of the paper's or the authors' code
    expect([...FITNESS_EXTENSIONS].sort()).toEqual(['capHeight', 'endsOffFeet', 'footing', 'headOnTop', 'mustEndOnFeet', 'mustEndUpright', 'timeOnFeet']);
    await expect(oracleEvaluate([genome], { ...p, fitness: { ...p.fitness, footing: 'two-limbs' } }, { kernel })).rejects.toThrow(/fitness\.footing/);
  });

  it('rejects malformed input with a message and exit code 2', () => {
    const bin = ensureOracleBuilt();
    for (const input of ['{', '{"format": 1}', '[1, 2]', '{"format":"upright-phenotype/1"}', '']) {
      const r = spawnSync(bin, ['-'], { input, encoding: 'utf8' });
      expect(r.status, input).toBe(2);
      expect(r.stderr).toMatch(/^ode-oracle: (the input is not valid JSON|bad phenotype|the input must be)/);
      expect(r.stdout).toBe('');
    }
    expect(spawnSync(bin, ['--contacts', '0', '-'], { input: '{}', encoding: 'utf8' }).status).toBe(2);
    expect(spawnSync(bin, ['--bogus'], { encoding: 'utf8' }).status).toBe(2);
  });
});

describe('upright phenotype', () => {
  it("prints the developed body, the brain and the evaluation parameters; bad input is exit 2", async () => {
    const kernel = await loadNodeKernel();
    const genomes = [0, 1].map((i) => randomGenome(Rng.from(3, i), kernel, worldPriors('authors')).genome);
    const r = spawnSync(BIN, ['phenotype', '-', '--world', 'authors', '--generation', '4', '--index', '1'], { input: JSON.stringify(genomes), encoding: 'utf8' });
    expect(r.stderr).toBe('');
    expect(r.status).toBe(0);
    expect(JSON.parse(r.stdout)).toEqual(JSON.parse(JSON.stringify(phenotypeOf(genomes[1], authors(4), kernel))));
    for (const [args, input] of [
      [['phenotype', '-'], '{'],
      [['phenotype', '-', '--index', '2'], JSON.stringify(genomes)],
      [['phenotype', '-', '--world', 'moon'], JSON.stringify(genomes[0])],
      [['phenotype', '-'], '{"version":1}'],
    ] as const) {
      const bad = spawnSync(BIN, [...args], { input, encoding: 'utf8' });
      expect(bad.status, args.join(' ')).toBe(2);
      expect(bad.stderr).toMatch(/^upright: /);
    }
  });
});
