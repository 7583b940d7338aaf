/**
 * The ODE oracle from Node (docs/oracle.md): scores genomes in ODE, the
 * authors' engine, with the authors' world, through wasm/oracle/ode-oracle.
 *
 *   const results = await oracleEvaluate(genomes, oracleParams(worldEvaluationParams('authors')), { kernel });
 *   results[i].fitness          // the fitness of params.fitness.variant
 *   results[i].paper.fitness    // both variants, always: .paper and .authorsCode
 *   results[i].flags            // [] or e.g. ['non-finite'], ['runaway-speed'], ['invalid-body'] (then fitness 0)
 *
 * `oracleParams` (shared/worlds.ts) gives the authors' 1 ms step whatever
 * step Rapier's world takes; the oracle steps at params.sim.dt and always
 * uses the authors' contact mu 1 (a force limit in ODE's mode 0).
 *
 * Each genome's phenotype (server/phenotype.ts) goes to one oracle process on
 * its stdin; at most `concurrency` (default and at most 2) run at once, in the
 * order given, and the results come back in that order. The binary is built
 * on first use (and rebuilt when its sources are newer) by
 * wasm/oracle/build.sh; without a C compiler or libode-dev, oracleEvaluate
 * rejects with an OracleUnavailableError that says what to install
 * (`oracleUnavailable()` tells beforehand).
 */
import { execFileSync, spawn } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, renameSync, rmSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import type { Genome } from '../shared/genome.ts';
import type { Kernel } from '../shared/kernel.ts';
import type { EvaluationParams } from '../shared/params.ts';
import { type PhenotypeExport, PhenotypeError, phenotypeOf } from './phenotype.ts';
import { loadNodeKernel } from './node-engine.ts';
import { FITNESS_PARAMS } from '../shared/run-params.ts';

/** Our own fitness rules (the table's source `choice`), which the C fitness does not have: every one the table will ever gain too. */
export const FITNESS_EXTENSIONS: readonly string[] = Object.entries(FITNESS_PARAMS.fields)
  .filter(([, node]) => node.kind === 'param' && node.source === 'choice')
  .map(([key]) => key);

export const ORACLE_DIR = fileURLToPath(new URL('../wasm/oracle/', import.meta.url));
export const ORACLE_BINARY = join(ORACLE_DIR, 'build', 'ode-oracle');
const SOURCES = ['ode-oracle.c', 'json.c', 'json.h', 'motor-probe.c', 'build.sh', '../kernel.c', '../ode/world.c', '../ode/world.h'].map((f) => join(ORACLE_DIR, f));
/** The machine is shared: never more oracle processes than this at once. */
export const MAX_ORACLE_PROCESSES = 2;

export class OracleUnavailableError extends Error {
  override name = 'OracleUnavailableError';
}

export interface OracleVariant {
  readonly fitness: number;
  readonly area: number;
  readonly damage: number;
  /** Per box, before the head factor, the exemptions and the scale. */
  readonly damageByLimb: readonly number[];
}

/** One line of ode-oracle's output. */
export interface OracleOutput {
  readonly paper: OracleVariant;
  readonly authorsCode: OracleVariant;
  readonly steps: number;
  readonly simSeconds: number;
  readonly z0: number;
  /** The head's centre at the end, Rapier coordinates (y up); null for a non-finite value. */
  readonly head: readonly (number | null)[];
  readonly flags: readonly string[];
  readonly notes: readonly string[];
  readonly limbs: number;
  /** dCollide's maximum contacts per pair, and the contact points made over the run. */
  readonly contacts: number;
  readonly contactPoints: number;
  /** ODE's warnings (e.g. "LCP internal error"), which do not stop a step. */
  readonly odeMessages: number;
  readonly firstOdeMessage: string;
}

export interface OracleResult extends OracleOutput {
  /** The fitness of params.fitness.variant (0 when flagged). */
  readonly fitness: number;
}

export interface OracleOptions {
  /** The kernel that develops the genomes (loaded when absent). */
  readonly kernel?: Kernel;
  /** Oracle processes at once, 1 or 2 (default 2). */
  readonly concurrency?: number;
  /** Extra ode-oracle options, e.g. ['--contacts', '1'] or ['--fmax', '100'] (docs/oracle.md). */
  readonly args?: readonly string[];
  /** Called as each creature is scored (in any order). */
  readonly onResult?: (index: number, result: OracleResult) => void;
}

/** Why the oracle cannot be built here, or null when it can. */
export function oracleUnavailable(): string | null {
  const has = (cmd: string, args: string[]) => {
    try {
      execFileSync(cmd, args, { stdio: 'ignore' });
      return true;
    } catch {
      return false;
    }
  };
  if (!has(process.env.CC ?? 'cc', ['--version'])) return 'no C compiler (cc): apt-get install gcc';
  if (!existsSync('/usr/include/ode/ode.h') && !has('pkg-config', ['--exists', 'ode'])) {
    return 'ODE headers not found (/usr/include/ode/ode.h): apt-get install libode-dev pkg-config';
  }
  if (!has('pkg-config', ['--exists', 'ode'])) return 'pkg-config does not know ODE: apt-get install pkg-config libode-dev';
  return null;
}

/** The oracle binary, built first when it is missing or older than a source. Throws OracleUnavailableError. */
export function ensureOracleBuilt(): string {
  const stale = !existsSync(ORACLE_BINARY) || SOURCES.some((f) => statSync(f).mtimeMs > statSync(ORACLE_BINARY).mtimeMs);
  if (!stale) return ORACLE_BINARY;
  const why = oracleUnavailable();
  if (why) throw new OracleUnavailableError(`the ODE oracle cannot be built: ${why}`);
  // build beside the old binary and rename, so that a concurrent build or run never sees half a file
  mkdirSync(join(ORACLE_DIR, 'build'), { recursive: true });
  const tmp = mkdtempSync(join(ORACLE_DIR, 'build', 'tmp-'));
  try {
    execFileSync('bash', [join(ORACLE_DIR, 'build.sh'), tmp], { stdio: ['ignore', 'ignore', 'pipe'] });
    renameSync(join(tmp, 'motor-probe'), join(ORACLE_DIR, 'build', 'motor-probe'));
    renameSync(join(tmp, 'ode-oracle'), ORACLE_BINARY);
  } catch (e) {
    const stderr = (e as { stderr?: Buffer }).stderr?.toString() ?? '';
    throw new OracleUnavailableError(`building the ODE oracle failed: ${stderr || (e as Error).message}`);
  } finally {
    rmSync(tmp, { recursive: true, force: true });
  }
  return ORACLE_BINARY;
}

/** Runs the oracle binary on one phenotype. Rejects with its stderr when it exits non-zero. */
export function runOracle(phenotype: PhenotypeExport | string, args: readonly string[] = [], binary = ORACLE_BINARY): Promise<OracleOutput> {
  return new Promise((resolve, reject) => {
    const child = spawn(binary, [...args, '-'], { stdio: ['pipe', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    child.stdout.setEncoding('utf8').on('data', (d: string) => (out += d));
    child.stderr.setEncoding('utf8').on('data', (d: string) => (err += d));
    child.on('error', reject);
    child.on('close', (code) => {
      if (code !== 0) return reject(new Error(`ode-oracle exited ${code}: ${err.trim()}`));
      try {
        resolve(JSON.parse(out) as OracleOutput);
      } catch {
        reject(new Error(`ode-oracle printed no JSON: ${out.slice(0, 200)}`));
      }
    });
    child.stdin.on('error', () => {}); // a child that exits early reports through 'close'
    child.stdin.end(typeof phenotype === 'string' ? phenotype : JSON.stringify(phenotype));
  });
}

function invalidResult(note: string): OracleResult {
  const none: OracleVariant = { fitness: 0, area: 0, damage: 0, damageByLimb: [] };
  return {
    fitness: 0,
    paper: none,
    authorsCode: none,
    steps: 0,
    simSeconds: 0,
    z0: 0,
    head: [],
    flags: ['invalid-body'],
    notes: [note],
    limbs: 0,
    contacts: 0,
    contactPoints: 0,
    odeMessages: 0,
    firstOdeMessage: '',
  };
}

/** Our fitness rules that these parameters turn on: the C fitness has none of them. */
export function fitnessExtensionsOn(params: EvaluationParams): string[] {
  const fitness = params.fitness as Readonly<Record<string, unknown>>;
  return FITNESS_EXTENSIONS.filter((k) => fitness[k] !== undefined && fitness[k] !== false);
}

/** The parameters with every one of our fitness rules taken off: the printed or the authors' fitness alone, which the oracle scores. */
export function withoutFitnessExtensions(params: EvaluationParams): EvaluationParams {
  const fitness: Record<string, unknown> = { ...params.fitness };
  for (const k of FITNESS_EXTENSIONS) delete fitness[k];
  return { ...params, fitness: fitness as EvaluationParams['fitness'] };
}

/** The fitness variant these parameters score by, of one oracle output. */
export function scoredVariant(out: OracleOutput, params: EvaluationParams): OracleVariant {
  return params.fitness.variant === 'authors-code' ? out.authorsCode : out.paper;
}

/** Scores every genome in ODE under these parameters; see the top of this file. */
export async function oracleEvaluate(genomes: readonly Genome[], params: EvaluationParams, opts: OracleOptions = {}): Promise<OracleResult[]> {
  // the C fitness implements the printed and the authors' rules, not our extensions: refuse rather than score something else
  const unsupported = fitnessExtensionsOn(params);
  if (unsupported.length) throw new Error(`the ODE oracle does not implement fitness.${unsupported.join(', fitness.')}`);
  const binary = ensureOracleBuilt();
  const kernel = opts.kernel ?? (await loadNodeKernel());
  const concurrency = Math.max(1, Math.min(MAX_ORACLE_PROCESSES, opts.concurrency ?? MAX_ORACLE_PROCESSES));
  const results: OracleResult[] = new Array(genomes.length);
  let next = 0;
  const score = async (genome: Genome): Promise<OracleResult> => {
    let phenotype: PhenotypeExport;
    try {
      phenotype = phenotypeOf(genome, params, kernel);
    } catch (e) {
      if (e instanceof PhenotypeError) return invalidResult(e.message);
      throw e;
    }
    const out = await runOracle(phenotype, opts.args ?? [], binary);
    return { ...out, fitness: scoredVariant(out, params).fitness };
  };
  const worker = async () => {
    while (next < genomes.length) {
      const i = next++;
      results[i] = await score(genomes[i]);
      opts.onResult?.(i, results[i]);
    }
  };
  await Promise.all(Array.from({ length: Math.min(concurrency, genomes.length) }, worker));
  return results;
}
