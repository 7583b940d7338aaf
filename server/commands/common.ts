/**
 * What the commands of `./bin/upright` share: how a command declares its
 * options (server/cli.ts parses them and writes the usage from them), the
 * usage error every bad input becomes (a message and exit code 2), and the
 * helpers for the options and arguments several commands take.
 */
import { readFileSync } from 'node:fs';
import type { parseArgs } from 'node:util';
import { Archive } from '../archive.ts';
import type { Evaluator } from '../evaluator.ts';
import { evolve } from '../evolve.ts';
import { loadNodeKernel } from '../node-engine.ts';
import { WorkerPool } from '../pool.ts';
import { progressPrinter } from '../progress.ts';
import { type EvolutionParams, PRESET_NAMES, type PresetName, applySettings, presetParams } from '../../shared/evolution.ts';
import { type WorldName, parseWorldName } from '../../shared/worlds.ts';

export const DEFAULT_DB = 'data/upright.db';

/** Bad input: printed as `upright: MESSAGE`, exit code 2. */
export class UsageError extends Error {}

export interface OptionSpec {
  readonly type: 'string' | 'boolean';
  readonly multiple?: boolean;
  /** The value's name in the usage: `--seed S`. */
  readonly value?: string;
  /** Shown without brackets in the usage (the command checks it). */
  readonly required?: boolean;
  /** The usage form it belongs to, when a command has two (gallery: build, or --import). */
  readonly form?: 1;
  readonly help: string;
}
export type Options = Readonly<Record<string, OptionSpec>>;

/** What node:util's parseArgs is given of each option (the rest is for the usage). */
type ArgsOptions<O extends Options> = { [K in keyof O & string]: { type: O[K]['type']; multiple: O[K] extends { multiple: true } ? true : false } };
type Values<O extends Options> = ReturnType<typeof parseArgs<{ options: ArgsOptions<O>; strict: true; allowPositionals: true }>>['values'];

export interface Command<O extends Options = Options> {
  readonly name: string;
  /** Its positional arguments as the usage shows them (`RUN_ID`, `FILE|-`); absent: it takes none. */
  readonly args?: string;
  /** What it does, a line or a few. */
  readonly help: readonly string[];
  /** What its second form does (options of `form: 1`). */
  readonly formHelp?: readonly string[];
  readonly options: O;
  run(values: Values<O>, positionals: string[]): Promise<void>;
}

/** Declares a command with its option values typed from its options. */
export function command<const O extends Options>(c: Command<O>): Command {
  return c as unknown as Command;
}

/** An integer option within [min, max]; `fallback` when it is absent (required when there is none). */
export function intOption(value: string | undefined, name: string, fallback: number | undefined, min: number, max: number): number {
  if (value === undefined) {
    if (fallback === undefined) throw new UsageError(`--${name} is required`);
    return fallback;
  }
  if (!/^-?\d+$/.test(value)) throw new UsageError(`--${name} must be an integer, got "${value}"`);
  const n = Number(value);
  if (!Number.isSafeInteger(n) || n < min || n > max) throw new UsageError(`--${name} must be between ${min} and ${max}, got ${value}`);
  return n;
}

/** --workers: the local pool's size (absent: the pool's default). */
export function workersOption(value: string | undefined): number | undefined {
  return value === undefined ? undefined : intOption(value, 'workers', undefined, 1, 256);
}

export function worldOption(value: string | undefined): WorldName {
  try {
    return parseWorldName(value);
  } catch (e) {
    throw new UsageError(`--world: ${(e as Error).message}`);
  }
}

/** The one id a command takes (RUN_ID, CREATURE_ID). */
export function idArgument(positionals: readonly string[], command: string, name: string): number {
  if (positionals.length !== 1) throw new UsageError(`${command} takes one ${name}`);
  return intOption(positionals[0], name, undefined, 1, Number.MAX_SAFE_INTEGER);
}

/** A run's parameters from --preset, --world and --set (and overrides of the command's own). */
export function runParamsOption(
  values: { preset?: string; world?: string; set?: string[] },
  overrides: Partial<EvolutionParams> = {},
): { preset: PresetName; world: WorldName; params: EvolutionParams } {
  const preset = values.preset as PresetName | undefined;
  if (!preset || !PRESET_NAMES.includes(preset)) throw new UsageError(`--preset must be one of ${PRESET_NAMES.join(', ')}`);
  const world = worldOption(values.world);
  return { preset, world, params: parametersOption(() => applySettings(presetParams(preset, overrides, world), values.set ?? [])) };
}

/** The parameters `make` builds (from options, --set settings); invalid ones are a usage error naming the parameter. */
export function parametersOption(make: () => EvolutionParams): EvolutionParams {
  try {
    return make();
  } catch (e) {
    const issues = (e as { issues?: { path: PropertyKey[]; message: string }[] }).issues;
    const what = issues ? issues.map((i) => `${i.path.map(String).join('.') || '(parameters)'}: ${i.message}`).join('; ') : (e as Error).message;
    throw new UsageError(`invalid parameters: ${what}`);
  }
}

export function readInput(file: string): string {
  try {
    return file === '-' ? readFileSync(0, 'utf8') : readFileSync(file, 'utf8');
  } catch (e) {
    throw new UsageError(`cannot read ${file === '-' ? 'stdin' : file}: ${(e as Error).message}`);
  }
}

/** The archive at --db (default DEFAULT_DB). */
export function openArchive(path: string | undefined): Archive {
  try {
    return Archive.open(path ?? DEFAULT_DB);
  } catch (e) {
    throw new UsageError(`cannot open the archive ${path ?? DEFAULT_DB}: ${(e as Error).message}`);
  }
}

/** Runs `f` on the archive at --db and closes it however `f` ends. */
export async function withArchive<T>(db: string | undefined, f: (archive: Archive, path: string) => T | Promise<T>): Promise<T> {
  const archive = openArchive(db);
  try {
    return await f(archive, db ?? DEFAULT_DB);
  } finally {
    archive.close();
  }
}

export function redisOption(url: string | undefined, workers: string | undefined): string | undefined {
  if (url === undefined) return undefined;
  if (!/^rediss?:\/\//.test(url)) throw new UsageError(`--redis must be a redis:// or rediss:// URL, got "${url}"`);
  if (workers !== undefined) throw new UsageError('--workers sizes the local pool; with --redis, start workers with ./bin/upright worker');
  return url;
}

/** Redis could not be reached (or is too old for BullMQ): a message, not a stack trace. */
export function unreachable(e: Error): never {
  throw new UsageError(e.message);
}

/** The evaluator of evolve and resume: the local pool, or the workers of a Redis queue (connected before any run is touched). */
export async function openEvaluator(workers: number | undefined, redis?: string): Promise<Evaluator> {
  return redis
    ? await import('../queue.ts').then((q) => q.QueueEvaluator.create({ url: redis, onStatus: q.queueStatusPrinter() }).catch(unreachable))
    : await WorkerPool.create(workers === undefined ? {} : { workers });
}

/** Evolves a run with `pool` until it finishes or Ctrl-C pauses it; prints its summary; closes the pool (the caller closes the archive). */
export async function runWithPool(archive: Archive, runId: number, pool: Evaluator): Promise<void> {
  let kernel;
  try {
    kernel = await loadNodeKernel();
  } catch (e) {
    await pool.close();
    throw e;
  }
  const controller = new AbortController();
  const stop = () => {
    process.stderr.write('\nupright: pausing: finishing the creatures in flight (Ctrl-C again to quit at once)\n');
    if (controller.signal.aborted) process.exit(130);
    controller.abort();
  };
  process.on('SIGINT', stop);
  process.on('SIGTERM', stop);
  try {
    const s = await evolve({ archive, evaluator: pool, kernel, runId, onProgress: progressPrinter(), signal: controller.signal });
    process.stdout.write(JSON.stringify({ runId, status: s.status, generations: s.generations, best: s.best }) + '\n');
  } catch (e) {
    archive.setRunStatus(runId, 'failed', (e as Error).message);
    throw e;
  } finally {
    process.off('SIGINT', stop);
    process.off('SIGTERM', stop);
    await pool.close();
  }
}
