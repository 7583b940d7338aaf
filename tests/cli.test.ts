import { spawnSync } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { Archive } from '../server/archive.ts';
import { type EvalOutcome, type Evaluator, InlineEvaluator } from '../server/evaluator.ts';
import { evolve } from '../server/evolve.ts';
import { presetParams } from '../shared/evolution.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { sampleCreature } from './fixtures/archive-creatures.ts';
import { parseGenome } from '../shared/genome.ts';
import { quadruped } from './helpers/genomes.ts';

const BIN = join(__dirname, '../bin/upright');
function run(args: string[], input?: string) {
  const r = spawnSync(BIN, args, { input, encoding: 'utf8', timeout: 60_000 });
  return { code: r.status, out: r.stdout, err: r.stderr };
}

describe('upright random', () => {
  it('prints a JSON array of valid random genomes, the same for the same seed', () => {
    const a = run(['random', '--seed', '7', '--count', '3']);
    expect(a.code).toBe(0);
    const genomes = JSON.parse(a.out) as unknown[];
    expect(genomes).toHaveLength(3);
    genomes.forEach((g) => parseGenome(g));
    expect(run(['random', '--seed', '7', '--count', '3']).out).toBe(a.out);
    expect(run(['random', '--seed', '8', '--count', '3']).out).not.toBe(a.out);
  });

  it('works from any directory, not only inside the repository', () => {
    const r = spawnSync(BIN, ['random', '--seed', '7', '--count', '1'], { cwd: '/', encoding: 'utf8', timeout: 60_000 });
    expect(r.stderr).toBe('');
    expect(r.status).toBe(0);
    expect(JSON.parse(r.stdout)).toHaveLength(1);
  });

  it('rejects a missing or malformed seed and count', () => {
    for (const args of [['random'], ['random', '--seed', 'x'], ['random', '--seed', '1', '--count', '0'], ['random', '--seed', '1', '--bogus']]) {
      const r = run(args);
      expect(r.code).toBe(2);
      expect(r.err).toMatch(/upright: /);
      expect(r.err).not.toMatch(/    at /); // a message, not a stack trace
    }
  });
});

describe('upright COMMAND --help', () => {
  it("prints the command's options as `help COMMAND` does, exit 0; an unknown option says where they are listed", () => {
    for (const cmd of ['evolve', 'stats', 'worker']) {
      const byHelp = run(['help', cmd]);
      expect(byHelp.code).toBe(0);
      expect(byHelp.out).toMatch(new RegExp(`^usage: upright ${cmd} `));
      for (const flag of ['--help', '-h']) expect(run([cmd, flag])).toEqual(byHelp);
    }
    // it wins over anything else on the line: nothing runs
    expect(run(['random', '--seed', 'x', '--help']).out).toBe(run(['help', 'random']).out);
    const bogus = run(['random', '--seed', '1', '--bogus']);
    expect(bogus.code).toBe(2);
    expect(bogus.err).toMatch(/Unknown option '--bogus'.*\(upright random --help lists its options\)\n$/s);
  });

  it("sets every command's options apart from their help, even a flag longer than its column", () => {
    const commands = run(['help']).out.split('\n').filter((l) => /^  [a-z]/.test(l)).map((l) => l.trim().split(' ')[0]);
    expect(commands).toContain('stats');
    for (const cmd of new Set(commands)) {
      const opts = run(['help', cmd]).out.split('\noptions:\n')[1] ?? '';
      for (const line of opts.split('\n').filter((l) => l.startsWith('  --'))) {
        expect(line, `${cmd}: ${line}`).toMatch(/^  --\S+( [^ ]+)?(  |$)/);
      }
    }
    const stats = run(['help', 'stats']).out.split('\n');
    expect(stats[stats.findIndex((l) => l.startsWith('  --engine ')) + 1]).toMatch(/^ {26}the physics engine/);
  });
});

describe('upright evaluate', () => {
  it('scores one genome from stdin and an array from a file', () => {
    const one = run(['evaluate', '-', '--generation', '0'], JSON.stringify(quadruped()));
    expect(one.code).toBe(0);
    const r = JSON.parse(one.out);
    for (const k of ['fitness', 'area', 'damage', 'steps', 'simSeconds', 'flags', 'gait']) expect(r).toHaveProperty(k);
    expect(r.steps).toBe(750);
    const many = run(['evaluate', '-', '--generation', '2'], JSON.stringify([quadruped(), quadruped()]));
    expect(many.code).toBe(0);
    const rs = JSON.parse(many.out);
    expect(rs).toHaveLength(2);
    expect(rs[0].simSeconds).toBeCloseTo(8.5, 9);
    expect(rs[0]).toEqual(rs[1]);
  });

  it('rejects bad input with a message that says what is wrong', () => {
    const cases: [string[], string | undefined, RegExp][] = [
      [['evaluate', '-'], 'not json', /not valid JSON/],
      [['evaluate', '-'], '{"version":1,"genes":"x"}', /invalid genome: genes/],
      [['evaluate', '-'], '[]', /empty array/],
      [['evaluate', '-'], JSON.stringify([quadruped(), { version: 2 }]), /genome 1: invalid genome/],
      [['evaluate', '/nonexistent/file.json'], undefined, /cannot read/],
      [['evaluate', '-', '--generation', '-1'], JSON.stringify(quadruped()), /--generation/],
      [['evaluate', '-', '--build', 'fast'], JSON.stringify(quadruped()), /--build/],
      [['evaluate', '-', '--dt', '1'], JSON.stringify(quadruped()), /--dt/],
      [['evaluate'], '', /one FILE/],
      [['fly'], undefined, /unknown command/],
    ];
    for (const [args, input, message] of cases) {
      const r = run(args, input);
      expect(r.code, args.join(' ')).toBe(2);
      expect(r.err).toMatch(message);
    }
    // a schema-valid genome that cannot develop into a valid body
    const headless = { ...quadruped(), genes: quadruped().genes.filter((g) => g.type !== 'HEAD') };
    const r = run(['evaluate', '-'], JSON.stringify(headless));
    expect(r.code).toBe(2);
    expect(r.err).toMatch(/not a valid body: no-head/);
  });
});

/** A port nothing listens on (it was free a moment ago, and nothing here binds it). */
async function closedPort(): Promise<number> {
  return new Promise((resolve, reject) => {
    const s = createServer().listen(0, '127.0.0.1', () => {
      const { port } = s.address() as { port: number };
      s.close(() => resolve(port));
    });
    s.on('error', reject);
  });
}

describe('upright evolve --redis', () => {
  it('with Redis unreachable exits 2 with a message, and leaves no run in the archive', async () => {
    const db = join(mkdtempSync(join(tmpdir(), 'upright-cli-')), 'unreachable.db');
    const r = run(['evolve', '--preset', 'quick', '--redis', `redis://127.0.0.1:${await closedPort()}`, '--db', db]);
    expect(r.code, r.err).toBe(2);
    expect(r.err).toMatch(/cannot reach Redis/);
    const archive = Archive.open(db);
    // no run "running" at generation -1, which a later serve would evolve on its own pool (and which would stop the gallery import)
    expect(archive.listRuns()).toEqual([]);
    archive.close();
  }, 60_000);
});

describe('a command writing into a pipe its reader has closed (| head)', () => {
  /** `upright ARGS | head -c 100` under bash: upright's exit status and everything it wrote to stderr. */
  function headOf(args: string[]) {
    const quoted = [BIN, ...args].map((a) => `'${a}'`).join(' ');
    const r = spawnSync('bash', ['-c', `${quoted} 2>"$ERR" | head -c 100 >/dev/null; echo "\${PIPESTATUS[0]}"; cat "$ERR"`], {
      encoding: 'utf8',
      timeout: 60_000,
      env: { ...process.env, ERR: join(mkdtempSync(join(tmpdir(), 'upright-pipe-')), 'stderr') },
    });
    const [status, ...stderr] = r.stdout.split('\n');
    return { status: Number(status), stderr: stderr.join('\n') };
  }

  it('exits 0 quietly, as Unix tools do, instead of dying on EPIPE', async () => {
    // Far more output than a pipe holds (64 KiB), so the writer is still writing when head has gone.
    const db = join(mkdtempSync(join(tmpdir(), 'upright-cli-')), 'export.db');
    const kernel = await loadNodeKernel();
    const a = Archive.open(db);
    const r = a.createRun({ preset: 'quick', seed: 1, params: presetParams('quick') });
    a.transaction(() => {
      for (let i = 0; i < 400; i++) a.insertCreature(sampleCreature(kernel, r.id, i));
    });
    a.close();
    for (const args of [['export', String(r.id), '--db', db], ['random', '--seed', '1', '--count', '2000']]) {
      const out = headOf(args);
      expect(out.stderr, args.join(' ')).toBe('');
      expect(out.status, args.join(' ')).toBe(0);
    }
  }, 60_000);
});

describe('upright export', () => {
  it('--positions: two runs of one seed export the same lines, whatever order their creatures finished in', async () => {
    const kernel = await loadNodeKernel();
    const folder = mkdtempSync(join(tmpdir(), 'upright-export-'));
    // The same run twice; the second evaluator reports each batch backwards, as a busy pool may.
    const backwards = (): Evaluator => {
      const inline = new InlineEvaluator();
      return {
        concurrency: 1,
        close: () => inline.close(),
        async map(jobs, onResult, signal) {
          const got: EvalOutcome[] = [];
          await inline.map(jobs, (o) => void got.push(o), signal);
          for (const o of got.reverse()) await onResult(o);
        },
      };
    };
    const dbs = [join(folder, 'forwards.db'), join(folder, 'backwards.db')];
    for (const [k, evaluator] of [new InlineEvaluator(), backwards()].entries()) {
      const archive = Archive.open(dbs[k]);
      const r = archive.createRun({ preset: 'quick', seed: 4, params: presetParams('quick', { population: 4, elite: 1, generations: 2 }) });
      expect((await evolve({ archive, evaluator, kernel, runId: r.id })).status).toBe('finished');
      archive.close();
    }
    const exported = (db: string, extra: string[] = []) => {
      const r = run(['export', '1', '--db', db, ...extra]);
      expect(r.code, r.err).toBe(0);
      return r.out.trim().split('\n');
    };
    // by id the two differ (ids follow completion order)...
    const [a, b] = dbs.map((db) => exported(db));
    expect(a).toHaveLength(12);
    expect(a).not.toEqual(b);
    // ...by place they agree, line for line
    const [pa, pb] = dbs.map((db) => exported(db, ['--positions']));
    expect(pa).toEqual(pb);
    const lines = pa.map((l) => JSON.parse(l));
    expect(lines[0]).not.toHaveProperty('id');
    expect(lines[0]).not.toHaveProperty('parents');
    expect(lines[0].parentsAt).toEqual([null, null]);
    // every later creature's parents are in the generation before it, by place; the default lines say the same with ids
    const byId = new Map(a.map((l) => JSON.parse(l)).map((c) => [c.id, c]));
    for (const [i, line] of a.map((l) => JSON.parse(l)).entries()) {
      expect(line.parentsAt, `line ${i}`).toEqual(line.parents.map((p: number | null) => (p === null ? null : [byId.get(p).generation, byId.get(p).index])));
      if (line.generation > 0) expect(line.parentsAt[0][0]).toBe(line.generation - 1);
    }
    expect(run(['export', '1', '--db', dbs[0], '--format', 'alife', '--positions']).code).toBe(2);
  }, 120_000);
});
