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
 * timestep, solver and ground come from them). ODE creatures never share
 * one: their slots step each creature's own world, so the batcher's
 * scheduling serves them unchanged.
 */
import type { Engine } from './engine.ts';
import type { Genome } from './genome.ts';
import type { EvaluationParams } from './params.ts';
import { type EvaluationResult, type SimulationOptions, Simulation, unsimulatedResult } from './simulate.ts';
import { type RapierWorld, buildWorld } from './world.ts';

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

/** What a result comes with: how many creatures, at most, shared its world while it ran (1: alone), and how many steps that world had taken when it joined. */
export interface BatchInfo {
  readonly shared: number;
  readonly joinedAt: number;
}

export type BatchResultHandler<T> = (tag: T, result: EvaluationResult, info: BatchInfo) => void;

interface Occupant<T> {
  readonly sim: Simulation;
  readonly tag: T;
  readonly joinedAt: number;
  shared: number;
}

/** One Rapier world and the creatures in it; for ODE creatures (sim.engine 'ode'), slots whose creatures each step a world of their own. */
class SharedWorld<T> {
  readonly world: RapierWorld | null;
  readonly slots: (Occupant<T> | null)[];
  /** Creatures taken so far. */
  taken = 0;
  active = 0;
  /** Steps taken so far. */
  steps = 0;

  constructor(
    readonly engine: Engine,
    readonly key: string,
    params: EvaluationParams,
    readonly capacity: number,
    readonly lifetime: number,
  ) {
    this.world = params.sim.engine === 'ode' ? null : buildWorld(engine.rapier, params.sim, GROUND_GROUPS);
    this.slots = Array.from({ length: capacity }, () => null);
  }

  /** It has taken all the creatures it will: it only steps those it has, and is freed when they end. */
  get retired(): boolean {
    return this.taken >= this.lifetime;
  }

  /** Builds the creature into a free slot; a creature that cannot be simulated comes back as its result at once. */
  add(job: BatchJob<T>): EvaluationResult | null {
    const slot = this.slots.indexOf(null);
    if (slot < 0 || this.retired) throw new Error('the world takes no more creatures');
    this.taken++;
    let sim: Simulation;
    try {
      const place = this.world ? { world: this.world, groups: slotGroups(slot) } : undefined;
      sim = new Simulation(this.engine, job.genome, job.params, job.options, place);
    } catch (e) {
      return unsimulatedResult(job.params, e);
    }
    this.slots[slot] = { sim, tag: job.tag, joinedAt: this.steps, shared: 0 };
    this.active++;
    for (const o of this.slots) if (o) o.shared = Math.max(o.shared, this.active);
    return null;
  }

  /** One step of every creature; those that end are reported, and their bodies disabled. */
  step(onResult: BatchResultHandler<T>): void {
    const slots = this.slots;
    const own = !this.world;
    let stepping = 0;
    for (let s = 0; s < slots.length; s++) {
      const o = slots[s];
      if (!o) continue;
      if (own ? o.sim.step() : o.sim.beforePhysics()) {
        stepping++;
        continue;
      }
      const result = o.sim.result();
      o.sim.dispose();
      slots[s] = null;
      this.active--;
      onResult(o.tag, result, { shared: o.shared, joinedAt: o.joinedAt });
    }
    if (!stepping) return;
    this.steps++;
    if (own) return;
    this.world!.step();
    for (let s = 0; s < slots.length; s++) slots[s]?.sim.afterPhysics();
  }

  free(): void {
    for (const o of this.slots) o?.sim.dispose();
    this.world?.free();
  }
}

export interface WorldBatcherOptions {
  /** Creatures at once per world, 1 to MAX_CREATURES_PER_WORLD. */
  perWorld: number;
  /** Creatures a world takes in its life before it is freed (default 8 × perWorld). */
  creaturesPerWorld?: number;
}

/** Creatures at once in all of a batcher's worlds (the kernel has 64 controller contexts). */
const MAX_ACTIVE = 2 * MAX_CREATURES_PER_WORLD;

/**
 * Evaluates the jobs it is given, perWorld at a time in a world of their
 * parameters, a slot taking the next waiting job as its creature ends; a job
 * waits while perWorld of its parameters run. A world that has taken
 * creaturesPerWorld creatures retires: it steps those it has until they end,
 * while a new world takes the next jobs as they leave. add() queues; run()
 * steps.
 */
export class WorldBatcher<T> {
  readonly perWorld: number;
  readonly creaturesPerWorld: number;
  private readonly waiting: { engine: Engine; job: BatchJob<T>; key: string; alone: boolean }[] = [];
  private readonly worlds: SharedWorld<T>[] = [];
  private soloWorlds = 0;
  /** A job came or a creature ended since the last place(). */
  private changed = false;
  private readonly onResult: BatchResultHandler<T>;

  constructor(onResult: BatchResultHandler<T>, opts: WorldBatcherOptions) {
    this.onResult = (tag, result, info) => {
      this.changed = true;
      onResult(tag, result, info);
    };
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
    this.changed = true;
  }

  /** Creatures queued or in a world. */
  get pending(): number {
    return this.waiting.length + this.active;
  }

  private get active(): number {
    return this.worlds.reduce((n, w) => n + w.active, 0);
  }

  /**
   * Places waiting jobs and steps every world, until nothing is left or
   * budgetMs has passed (checked between steps). Returns whether work remains.
   */
  run(budgetMs = Infinity): boolean {
    const start = budgetMs === Infinity ? 0 : performance.now();
    for (;;) {
      if (this.changed) this.place();
      if (!this.worlds.length) return false;
      for (const w of this.worlds) w.step(this.onResult);
      for (let i = this.worlds.length - 1; i >= 0; i--) {
        const w = this.worlds[i];
        if (w.active === 0 && (w.retired || !this.waiting.some((x) => x.key === w.key))) {
          w.free();
          this.worlds.splice(i, 1);
        }
      }
      if (budgetMs !== Infinity && performance.now() - start >= budgetMs) return this.pending > 0;
    }
  }

  /** Puts waiting jobs, in order, into free slots of their key's world (a new one when there is none, or it retired). */
  private place(): void {
    this.changed = false;
    let active = this.active;
    for (let i = 0; i < this.waiting.length && active < MAX_ACTIVE; ) {
      const x = this.waiting[i];
      // perWorld creatures at once per key, a retired world's included: fewer live creatures step faster than many
      let running = 0;
      let w: SharedWorld<T> | undefined;
      for (const v of this.worlds) {
        if (v.key !== x.key) continue;
        running += v.active;
        if (!v.retired) w = v;
      }
      if (running >= (x.alone ? 1 : this.perWorld)) {
        i++; // waits for a slot
        continue;
      }
      if (!w) {
        w = new SharedWorld<T>(x.engine, x.key, x.job.params, x.alone ? 1 : this.perWorld, x.alone ? 1 : this.creaturesPerWorld);
        this.worlds.push(w);
      }
      this.waiting.splice(i, 1);
      const unsimulated = w.add(x.job);
      if (unsimulated) this.onResult(x.job.tag, unsimulated, { shared: 0, joinedAt: w.steps });
      else active++;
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
): { results: EvaluationResult[]; info: BatchInfo[] } {
  const results: EvaluationResult[] = new Array(jobs.length);
  const info: BatchInfo[] = new Array(jobs.length);
  const batcher = new WorldBatcher<number>((i, r, x) => {
    results[i] = r;
    info[i] = x;
  }, opts);
  try {
    for (const [i, j] of jobs.entries()) batcher.add(engine, { ...j, tag: i });
    batcher.run();
  } finally {
    batcher.dispose();
  }
  return { results, info };
}
