/**
 * Several creatures in one Rapier world, each scored to exactly the bits of
 * its own one-creature evaluation (evaluate() in ./simulate.ts, which the
 * browser replays).
 *
 * Rapier's cost per step has a fixed part per world, and its solver works
 * per island, so K creatures in one world cost less than K worlds
 * (docs/PERFORMANCE.md, "Batched evaluation"). They are kept apart by
 * collision groups: a 32-bit InteractionGroups value is 16 membership bits
 * and 16 filter bits, and the ground, which must touch every creature, takes
 * one, so a world holds at most 15 at once. A creature that ends (or is
 * flagged) has its bodies disabled, never removed: removing bodies changed
 * other creatures' results. Its slot then takes the next creature waiting
 * for a world of the same parameters; a world that has taken
 * `creaturesPerWorld` creatures stops taking more and is freed once its last
 * one ends, so disabled bodies do not pile up.
 *
 * Only creatures with equal SimParams share a world (the world's gravity,
 * timestep, solver and ground come from them).
 */
import type { Engine } from './engine.ts';
import type { Genome } from './genome.ts';
import type { EvaluationParams } from './params.ts';
import { type EvaluationResult, type RapierWorld, type SimulationOptions, Simulation, buildWorld, unsimulatedResult } from './simulate.ts';

/** Creatures at once in one world: collision groups allow 15 beside the ground. */
export const MAX_CREATURES_PER_WORLD = 15;

/** Collision groups as Rapier packs them: membership in the high 16 bits, filter in the low 16. */
const groups = (membership: number, filter: number) => ((membership << 16) | filter) >>> 0;
/** The ground is in group 15 and touches groups 0–14. */
const GROUND_GROUPS = groups(1 << 15, 0x7fff);
/** The creature in slot s (0–14) is in group s and touches its own group and the ground's. */
export const slotGroups = (slot: number): number => groups(1 << slot, (1 << slot) | (1 << 15));

/** The same world parameters, so the same world. */
export function worldKey(params: EvaluationParams): string {
  return JSON.stringify(params.sim);
}

export interface BatchJob<T = unknown> {
  readonly genome: Genome;
  readonly params: EvaluationParams;
  readonly options?: SimulationOptions;
  /** Handed back with the result. */
  readonly tag: T;
}

/** What a result comes with: how many creatures, at most, shared its world while it ran (1: alone). */
export interface BatchInfo {
  readonly shared: number;
}

export type BatchResultHandler<T> = (tag: T, result: EvaluationResult, info: BatchInfo) => void;

interface Occupant<T> {
  readonly sim: Simulation;
  readonly tag: T;
  shared: number;
}

/** One Rapier world and the creatures in it. */
class SharedWorld<T> {
  readonly world: RapierWorld;
  readonly slots: (Occupant<T> | null)[];
  /** Creatures taken so far. */
  taken = 0;
  active = 0;

  constructor(
    readonly engine: Engine,
    readonly key: string,
    params: EvaluationParams,
    readonly capacity: number,
    readonly lifetime: number,
  ) {
    this.world = buildWorld(engine.rapier, params.sim, GROUND_GROUPS);
    this.slots = Array.from({ length: capacity }, () => null);
  }

  get open(): boolean {
    return this.active < this.capacity && this.taken < this.lifetime;
  }

  /** Builds the creature into a free slot; a creature that cannot be simulated comes back as its result at once. */
  add(job: BatchJob<T>): EvaluationResult | null {
    const slot = this.slots.indexOf(null);
    if (slot < 0 || !this.open) throw new Error('the world is full');
    this.taken++;
    let sim: Simulation;
    try {
      sim = new Simulation(this.engine, job.genome, job.params, job.options, { world: this.world, groups: slotGroups(slot) });
    } catch (e) {
      return unsimulatedResult(job.params, e);
    }
    this.slots[slot] = { sim, tag: job.tag, shared: 0 };
    this.active++;
    for (const o of this.slots) if (o) o.shared = Math.max(o.shared, this.active);
    return null;
  }

  /** One step of every creature; those that end are reported, and their bodies disabled. */
  step(onResult: BatchResultHandler<T>): void {
    const slots = this.slots;
    let stepping = 0;
    for (let s = 0; s < slots.length; s++) {
      const o = slots[s];
      if (!o) continue;
      if (o.sim.beforePhysics()) {
        stepping++;
        continue;
      }
      const result = o.sim.result();
      o.sim.dispose();
      slots[s] = null;
      this.active--;
      onResult(o.tag, result, { shared: o.shared });
    }
    if (!stepping) return;
    this.world.step();
    for (let s = 0; s < slots.length; s++) slots[s]?.sim.afterPhysics();
  }

  free(): void {
    for (const o of this.slots) o?.sim.dispose();
    this.world.free();
  }
}

export interface WorldBatcherOptions {
  /** Creatures at once per world, 1 to MAX_CREATURES_PER_WORLD. */
  perWorld: number;
  /** Creatures a world takes in its life before it is freed (default 8 × perWorld). */
  creaturesPerWorld?: number;
}

/**
 * Evaluates the jobs it is given, perWorld at a time in each world, refilling
 * a world's slots as its creatures end. add() queues; run() steps.
 */
export class WorldBatcher<T> {
  readonly perWorld: number;
  readonly creaturesPerWorld: number;
  private readonly waiting: { engine: Engine; job: BatchJob<T>; key: string; alone: boolean }[] = [];
  private readonly worlds: SharedWorld<T>[] = [];
  private soloWorlds = 0;

  constructor(
    private readonly onResult: BatchResultHandler<T>,
    opts: WorldBatcherOptions,
  ) {
    if (!Number.isInteger(opts.perWorld) || opts.perWorld < 1 || opts.perWorld > MAX_CREATURES_PER_WORLD) {
      throw new Error(`perWorld must be an integer from 1 to ${MAX_CREATURES_PER_WORLD}, got ${opts.perWorld}`);
    }
    this.perWorld = opts.perWorld;
    this.creaturesPerWorld = opts.creaturesPerWorld ?? 8 * opts.perWorld;
  }

  /** Queues a job. alone: in a world of its own (e.g. the retry of a job whose world crashed). */
  add(engine: Engine, job: BatchJob<T>, alone = false): void {
    // a world of its own gets a key of its own
    const key = alone ? `alone:${this.soloWorlds++}` : `${engine.build}:${worldKey(job.params)}`;
    this.waiting.push({ engine, job, key, alone });
  }

  /** Creatures queued or in a world. */
  get pending(): number {
    return this.waiting.length + this.worlds.reduce((n, w) => n + w.active, 0);
  }

  /**
   * Places waiting jobs and steps every world, until nothing is left or
   * budgetMs has passed (checked between steps). Returns whether work remains.
   */
  run(budgetMs = Infinity): boolean {
    const start = budgetMs === Infinity ? 0 : performance.now();
    for (;;) {
      this.place();
      if (!this.worlds.length) return false;
      for (const w of this.worlds) w.step(this.onResult);
      for (let i = this.worlds.length - 1; i >= 0; i--) {
        const w = this.worlds[i];
        if (w.active === 0 && (!w.open || !this.waiting.some((x) => x.key === w.key))) {
          w.free();
          this.worlds.splice(i, 1);
        }
      }
      if (budgetMs !== Infinity && performance.now() - start >= budgetMs) return this.pending > 0;
    }
  }

  /** Puts waiting jobs into open worlds of their key, opening new worlds as needed. */
  private place(): void {
    for (let i = 0; i < this.waiting.length; ) {
      const x = this.waiting[i];
      let w = this.worlds.find((v) => v.key === x.key && v.open);
      if (!w) {
        w = new SharedWorld<T>(x.engine, x.key, x.job.params, x.alone ? 1 : this.perWorld, x.alone ? 1 : this.creaturesPerWorld);
        this.worlds.push(w);
      }
      this.waiting.splice(i, 1);
      const unsimulated = w.add(x.job);
      if (unsimulated) this.onResult(x.job.tag, unsimulated, { shared: 0 });
    }
  }

  /** Frees every world; jobs still queued or running are dropped unreported. */
  dispose(): void {
    for (const w of this.worlds) w.free();
    this.worlds.length = 0;
    this.waiting.length = 0;
  }
}

/** Evaluates every job, perWorld at a time per world; results in the jobs' order, each the same bits as evaluate()'s. */
export function evaluateBatched(
  engine: Engine,
  jobs: readonly Omit<BatchJob, 'tag'>[],
  opts: WorldBatcherOptions,
): { results: EvaluationResult[]; shared: number[] } {
  const results: EvaluationResult[] = new Array(jobs.length);
  const shared: number[] = new Array(jobs.length).fill(0);
  const batcher = new WorldBatcher<number>((i, r, info) => {
    results[i] = r;
    shared[i] = info.shared;
  }, opts);
  try {
    for (const [i, j] of jobs.entries()) batcher.add(engine, { ...j, tag: i });
    batcher.run();
  } finally {
    batcher.dispose();
  }
  return { results, shared };
}
