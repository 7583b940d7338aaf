/**
 * A genome's phenotype written out for another physics engine (the ODE
 * oracle, wasm/oracle, docs/oracle.md): the evaluation parameters, every box
 * with its pose, mass and hinge exactly as shared/develop.ts builds it, and
 * the brain as shared/brain.ts resolves it, so nothing about development or
 * the brain is written twice.
 *
 * Coordinates are Rapier's (and ours): y is up, gravity along −y. Positions
 * are develop's, the creature resting with its lowest point at height 0; the
 * drop height is NOT applied: the consumer lifts every box by `dropHeight`.
 */
import { readFileSync } from 'node:fs';
import { parseArgs } from 'node:util';
import { type Genome, type LimbType, GenomeError, parseGenome } from '../shared/genome.ts';
import type { Kernel, BrainSpec } from '../shared/kernel.ts';
import { type EvaluationParams, type GenerationSchedule, scheduleFor } from '../shared/params.ts';
import { develop } from '../shared/develop.ts';
import { checkQuality } from '../shared/quality.ts';
import { buildBrain } from '../shared/brain.ts';
import { limbMasses } from '../shared/world.ts';
import { parseWorldName, worldEvaluationParams } from '../shared/worlds.ts';
import { loadNodeKernel } from './node-engine.ts';

export const PHENOTYPE_FORMAT = 'upright-phenotype/1';

export interface PhenotypeBox {
  readonly type: LimbType;
  /** Full extents (m) along the box's own x, y, z. */
  readonly size: readonly number[];
  /** Under the world's mass law (sim.massLaw), and the box's principal moments about its own axes. */
  readonly mass: number;
  readonly inertia: readonly number[];
  /** Centre at the start, lowest point of the creature at y = 0 (before the drop). */
  readonly position: readonly number[];
  /** Orientation at the start, quaternion x, y, z, w (Rapier's order; ODE's is w, x, y, z). */
  readonly rotation: readonly number[];
  /** −1 for the root; otherwise the box this one is hinged to (always a lower index). */
  readonly parent: number;
  /** Hinge anchor in the parent's frame and in this box's frame; axis (unit) in this box's frame. */
  readonly anchorParent: readonly number[];
  readonly anchorChild: readonly number[];
  readonly axis: readonly number[];
  /** Hinge angle limits (rad), the child's turn about `axis` relative to the parent, 0 in the initial pose. */
  readonly limits: readonly number[];
}

export interface PhenotypeExport {
  readonly format: typeof PHENOTYPE_FORMAT;
  readonly params: EvaluationParams;
  readonly schedule: GenerationSchedule;
  /** Physics steps of the evaluation, round(schedule.seconds / dt), and of the settle (scoring primes at this step). */
  readonly steps: number;
  readonly settleSteps: number;
  /** The lift the consumer applies to every box (sim.dropHeight, 0 when absent); not in `position`. */
  readonly dropHeight: number;
  readonly up: readonly number[];
  readonly head: number;
  readonly boxes: readonly PhenotypeBox[];
  readonly brain: BrainSpec;
}

export class PhenotypeError extends Error {
  override name = 'PhenotypeError';
}

/** The phenotype of a genome under these parameters; throws PhenotypeError for a body that fails the quality checks. */
export function phenotypeOf(genome: Genome, params: EvaluationParams, kernel: Kernel): PhenotypeExport {
  const body = develop(genome, kernel);
  const problems = checkQuality(genome, body);
  if (problems.length) throw new PhenotypeError(`invalid body: ${problems.map((p) => p.message).join('; ')}`);
  const { sim } = params;
  const schedule = scheduleFor(params.fitness, params.generation);
  // the same step counts as shared/simulate.ts's Simulation
  const steps = Math.round(schedule.seconds / sim.dt);
  const settleSteps = Math.min(Math.round(sim.settleSeconds / sim.dt), steps);
  const masses = limbMasses(body, sim);
  return {
    format: PHENOTYPE_FORMAT,
    params,
    schedule,
    steps,
    settleSteps,
    dropHeight: sim.dropHeight ?? 0,
    up: [0, 1, 0],
    head: body.limbs.findIndex((l) => l.type === 'HEAD'),
    boxes: body.limbs.map((l, i) => ({
      type: l.type,
      size: [...l.size],
      mass: masses[i].mass,
      inertia: [...masses[i].inertia],
      position: [...l.position],
      rotation: [...l.rotation],
      parent: l.parent,
      anchorParent: [...l.anchorParent],
      anchorChild: [...l.anchorChild],
      axis: [...l.axis],
      limits: [...l.limits],
    })),
    brain: buildBrain(body),
  };
}

/**
 * `./bin/upright phenotype FILE|- [--world W] [--generation G] [--index K]`: one JSON
 * object for a genome, or for the K-th (default 0) of an array. Bad input
 * prints `upright: …` and exits 2, as every command does (cli.ts).
 */
export async function cmdPhenotype(args: string[]): Promise<void> {
  try {
    const { values, positionals } = parseArgs({
      args,
      options: { world: { type: 'string' }, generation: { type: 'string' }, index: { type: 'string' } },
      allowPositionals: true,
      strict: true,
    });
    if (positionals.length !== 1) throw new PhenotypeError('phenotype takes one FILE (or - for stdin)');
    let world;
    try {
      world = parseWorldName(values.world);
    } catch (e) {
      throw new PhenotypeError(`--world: ${(e as Error).message}`);
    }
    const generation = integer(values.generation, 'generation', 0, 100000);
    const index = integer(values.index, 'index', 0, 1e6);
    const file = positionals[0];
    let text: string;
    try {
      text = file === '-' ? readFileSync(0, 'utf8') : readFileSync(file, 'utf8');
    } catch (e) {
      throw new PhenotypeError(`cannot read ${file === '-' ? 'stdin' : file}: ${(e as Error).message}`);
    }
    let data: unknown;
    try {
      data = JSON.parse(text);
    } catch (e) {
      throw new PhenotypeError(`input is not valid JSON: ${(e as Error).message}`);
    }
    const items = Array.isArray(data) ? data : [data];
    if (index >= items.length) throw new PhenotypeError(`--index ${index}: the input holds ${items.length} genome(s)`);
    const genome = parseGenome(items[index]);
    const kernel = await loadNodeKernel();
    process.stdout.write(JSON.stringify(phenotypeOf(genome, worldEvaluationParams(world, { generation }), kernel)) + '\n');
  } catch (e) {
    const known = e instanceof PhenotypeError || e instanceof GenomeError || (e as { code?: string })?.code?.startsWith?.('ERR_PARSE_ARGS');
    if (!known) throw e;
    process.stderr.write(`upright: ${(e as Error).message}\n`);
    process.exitCode = 2;
  }
}

function integer(value: string | undefined, name: string, min: number, max: number): number {
  if (value === undefined) return 0;
  const n = Number(value);
  if (!/^\d+$/.test(value) || n < min || n > max) throw new PhenotypeError(`--${name} must be an integer in [${min}, ${max}], got "${value}"`);
  return n;
}
