/**
 * The archive of evolution runs: one SQLite file (docs/archive.md) holding
 * runs, every evaluated creature and per-generation statistics. It is meant
 * to survive the process being killed at any instant: WAL journal, and each
 * creature is written in its own transaction, so after a crash the archive
 * holds exactly the creatures whose insert had returned.
 */
import type { PedigreeRow as GenealogyRow } from '../shared/genealogy.ts';
import { mkdirSync } from 'node:fs';
import { dirname } from 'node:path';
import { deflateRawSync, inflateRawSync } from 'node:zlib';
import Database from 'better-sqlite3';
import type { GaitFigures } from '../shared/fitness.ts';
import { type Genome, encodeGenome, parseGenome } from '../shared/genome.ts';
import { type EvolutionParams, evolutionParamsSchema } from '../shared/evolution.ts';
import { RUN_STATUSES, type RunStatus } from '../shared/run-params.ts';
import { MAX_RUN_CREATURES } from '../shared/api.ts';

export { RUN_STATUSES, type RunStatus };

export interface RunRecord {
  id: number;
  preset: string;
  seed: number;
  /** Parsed where they leave the archive, once: typed everywhere after. */
  params: EvolutionParams;
  status: RunStatus;
  /** Highest generation with any creature, -1 if none. */
  generation: number;
  createdAt: string;
  updatedAt: string;
  note: string | null;
}

export interface CreatureInput {
  runId: number;
  generation: number;
  index: number;
  genome: Genome;
  fitness: number;
  area: number;
  damage: number;
  steps: number;
  simSeconds: number;
  limbs: number;
  gait: GaitFigures;
  flags: readonly string[];
  notes: readonly string[];
  /** Creature ids of the parents (same run, earlier generation). */
  parentA: number | null;
  parentB: number | null;
  /** 'random' | 'elite' | 'crossover' | 'picking' | 'mutate-a' | 'mutate-b' | 'grafting' */
  operator: string;
  elite: boolean;
  /** Share of genes taken from parent A (0..1), null when not applicable. */
  geneShareA: number | null;
  /** Attempts needed (quality regeneration, or generation-0 screening try index). */
  tries: number;
}

export interface CreatureRecord extends CreatureInput {
  id: number;
}

/** A creature without its genome: what list pages need. */
export type CreatureSummary = Omit<CreatureRecord, 'genome'>;

/** A creature's own figures: everything but its run, genome and parents (which differ by where it is copied to). */
export type CreatureFields = Omit<CreatureInput, 'runId' | 'genome' | 'parentA' | 'parentB'>;

/** Copies a creature's own figures, whatever shape holds them (a record, an API object, a gallery entry). */
export function creatureFields(c: CreatureFields): CreatureFields & { flags: string[]; notes: string[] } {
  return {
    generation: c.generation,
    index: c.index,
    fitness: c.fitness,
    area: c.area,
    damage: c.damage,
    steps: c.steps,
    simSeconds: c.simSeconds,
    limbs: c.limbs,
    gait: { ...c.gait },
    flags: [...c.flags],
    notes: [...c.notes],
    operator: c.operator,
    elite: c.elite,
    geneShareA: c.geneShareA,
    tries: c.tries,
  };
}

export interface GenerationStats {
  runId: number;
  generation: number;
  evaluated: number;
  mean: number;
  sd: number;
  best: number;
  bestCreatureId: number | null;
  beta: number | null;
  screeningTries: number | null;
  screeningMean: number | null;
  screeningSd: number | null;
  complete: boolean;
  updatedAt: string;
}

/** A light pedigree row (no genome): what shared/genealogy.ts reads, plus the index. */
export interface PedigreeRow extends GenealogyRow {
  index: number;
}

/** The screening table's row: running aggregates, m2 being Welford's sum of squared deviations. */
export interface ScreeningAggregate {
  tries: number;
  flagged: number;
  mean: number;
  m2: number;
}

export interface CreatureQuery {
  generation?: number;
  minFitness?: number;
  maxFitness?: number;
  sort?: 'fitness' | 'index' | 'generation';
  order?: 'asc' | 'desc';
  limit?: number;
  offset?: number;
}

/**
 * Schema migrations, applied in order, each once, each in its own
 * transaction. Never edit a released one: append a new version instead
 * (docs/archive.md, "Migrations").
 */
const MIGRATIONS: readonly { version: number; sql: string }[] = [
  {
    version: 1,
    sql: `
      CREATE TABLE runs (
        id         INTEGER PRIMARY KEY,
        preset     TEXT    NOT NULL,
        seed       INTEGER NOT NULL,
        params     TEXT    NOT NULL,
        status     TEXT    NOT NULL CHECK (status IN ('running', 'paused', 'stopped', 'finished', 'failed')),
        note       TEXT,
        created_at TEXT    NOT NULL,
        updated_at TEXT    NOT NULL
      );
      CREATE TABLE creatures (
        id           INTEGER PRIMARY KEY,
        run_id       INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
        generation   INTEGER NOT NULL CHECK (generation >= 0),
        idx          INTEGER NOT NULL CHECK (idx >= 0),
        genome       BLOB    NOT NULL,
        fitness      REAL    NOT NULL,
        area         REAL    NOT NULL,
        damage       REAL    NOT NULL,
        steps        INTEGER NOT NULL,
        sim_seconds  REAL    NOT NULL,
        limbs        INTEGER NOT NULL,
        head_above   REAL    NOT NULL,
        limbs_touched INTEGER NOT NULL,
        two_limb_support REAL NOT NULL,
        head_speed   REAL    NOT NULL,
        distance     REAL    NOT NULL,
        head_height  REAL    NOT NULL,
        flags        TEXT    NOT NULL,
        notes        TEXT    NOT NULL,
        parent_a     INTEGER REFERENCES creatures(id),
        parent_b     INTEGER REFERENCES creatures(id),
        operator     TEXT    NOT NULL,
        elite        INTEGER NOT NULL CHECK (elite IN (0, 1)),
        gene_share_a REAL,
        tries        INTEGER NOT NULL,
        UNIQUE (run_id, generation, idx)
      );
      CREATE INDEX creatures_by_fitness ON creatures(run_id, generation, fitness);
      CREATE TABLE generations (
        run_id           INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
        generation       INTEGER NOT NULL,
        evaluated        INTEGER NOT NULL,
        mean             REAL    NOT NULL,
        sd               REAL    NOT NULL,
        best             REAL    NOT NULL,
        best_creature_id INTEGER REFERENCES creatures(id) ON DELETE SET NULL,
        beta             REAL,
        screening_tries  INTEGER,
        screening_mean   REAL,
        screening_sd     REAL,
        complete         INTEGER NOT NULL CHECK (complete IN (0, 1)),
        updated_at       TEXT    NOT NULL,
        PRIMARY KEY (run_id, generation)
      );
      CREATE TABLE screening (
        run_id  INTEGER PRIMARY KEY REFERENCES runs(id) ON DELETE CASCADE,
        tries   INTEGER NOT NULL,
        flagged INTEGER NOT NULL,
        mean    REAL    NOT NULL,
        m2      REAL    NOT NULL
      );
    `,
  },
  {
    // archive-wide facts, e.g. which gallery files were imported (server/gallery.ts)
    version: 2,
    sql: `
      CREATE TABLE meta (
        key        TEXT PRIMARY KEY,
        value      TEXT NOT NULL,
        updated_at TEXT NOT NULL
      );
    `,
  },
];

export const SCHEMA_VERSION = MIGRATIONS[MIGRATIONS.length - 1].version;

interface RunRow {
  id: number;
  preset: string;
  seed: number;
  params: string;
  status: RunStatus;
  note: string | null;
  created_at: string;
  updated_at: string;
  generation: number;
}

interface CreatureRow {
  id: number;
  run_id: number;
  generation: number;
  idx: number;
  genome: Buffer;
  fitness: number;
  area: number;
  damage: number;
  steps: number;
  sim_seconds: number;
  limbs: number;
  head_above: number;
  limbs_touched: number;
  two_limb_support: number;
  head_speed: number;
  distance: number;
  head_height: number;
  flags: string;
  notes: string;
  parent_a: number | null;
  parent_b: number | null;
  operator: string;
  elite: number;
  gene_share_a: number | null;
  tries: number;
}

interface ScreeningRow {
  tries: number;
  flagged: number;
  mean: number;
  m2: number;
}

interface GenerationRow {
  run_id: number;
  generation: number;
  evaluated: number;
  mean: number;
  sd: number;
  best: number;
  best_creature_id: number | null;
  beta: number | null;
  screening_tries: number | null;
  screening_mean: number | null;
  screening_sd: number | null;
  complete: number;
  updated_at: string;
}

const RUN_SELECT = `SELECT r.*, (SELECT COALESCE(MAX(c.generation), -1) FROM creatures c WHERE c.run_id = r.id) AS generation FROM runs r`;
const SORT_COLUMNS = { fitness: 'fitness', index: 'idx', generation: 'generation' } as const;
/** Every column of a creature but its genome. */
const SUMMARY_COLUMNS =
  'id, run_id, generation, idx, fitness, area, damage, steps, sim_seconds, limbs, head_above, limbs_touched, two_limb_support, ' +
  'head_speed, distance, head_height, flags, notes, parent_a, parent_b, operator, elite, gene_share_a, tries';
/** Rows fetched per query while iterating; see iterateCreatures. */
const ITERATE_PAGE = 256;

function now(): string {
  return new Date().toISOString();
}

function checkInt(name: string, v: number, min = 0): void {
  if (!Number.isSafeInteger(v) || v < min) throw new RangeError(`${name} must be an integer >= ${min}, got ${v}`);
}

function checkFinite(name: string, v: number | null): void {
  // SQLite stores NaN as NULL, which would come back as a different value
  if (v !== null && !Number.isFinite(v)) throw new RangeError(`${name} must be a finite number, got ${v}`);
}

/** Why a run cannot be bred on: its generation count ('generations') or what it holds ('excerpt'). */
export interface ExtensionRefusal {
  readonly reason: 'generations' | 'excerpt';
  readonly message: string;
}

/** What Archive.extendRun throws for a refused extension. */
export class ExtensionRefused extends RangeError {
  readonly reason: ExtensionRefusal['reason'];
  constructor(r: ExtensionRefusal) {
    super(r.message);
    this.reason = r.reason;
  }
}

export class Archive {
  private readonly db: Database.Database;
  private readonly stmt: ReturnType<typeof prepareStatements>;
  private dbstat: Database.Statement | null | undefined;
  private readonly queryCache = new Map<string, Database.Statement>();
  private readonly insertTx: (c: CreatureInput) => number;

  /** Opens (creating if needed) the archive at path; ':memory:' gives a throwaway one. */
  static open(path: string): Archive {
    if (path !== ':memory:' && path !== '') mkdirSync(dirname(path), { recursive: true });
    const db = new Database(path);
    try {
      // wait for another connection's write lock instead of failing at once
      db.pragma('busy_timeout = 5000');
      db.pragma('journal_mode = WAL');
      // in WAL mode NORMAL loses no committed transaction when the process dies;
      // only an OS crash or power cut can drop the last few (docs/archive.md)
      db.pragma('synchronous = NORMAL');
      db.pragma('foreign_keys = ON');
      migrate(db, path);
      return new Archive(db);
    } catch (e) {
      db.close();
      throw e;
    }
  }

  private constructor(db: Database.Database) {
    this.db = db;
    this.stmt = prepareStatements(db);
    // IMMEDIATE takes the write lock up front, so the existence check and the
    // insert see the same state even with another writer on the file
    this.insertTx = db.transaction((c: CreatureInput) => this.insertLocked(c)).immediate;
  }

  close(): void {
    if (this.db.open) this.db.close();
  }

  /** createdAt (ISO time) defaults to now; an imported run keeps its original one. */
  createRun(r: { preset: string; seed: number; params: EvolutionParams; createdAt?: string }): RunRecord {
    checkInt('seed', r.seed, Number.MIN_SAFE_INTEGER);
    const t = now();
    if (r.createdAt !== undefined && Number.isNaN(Date.parse(r.createdAt))) throw new RangeError(`createdAt must be an ISO time, got "${r.createdAt}"`);
    const id = Number(this.stmt.insertRun.run(r.preset, r.seed, JSON.stringify(r.params), r.createdAt ?? t, t).lastInsertRowid);
    return this.getRun(id)!;
  }

  getRun(id: number): RunRecord | null {
    const row = this.stmt.getRun.get(id) as RunRow | undefined;
    return row ? toRun(row) : null;
  }

  /** Newest first. */
  listRuns(): RunRecord[] {
    return (this.stmt.listRuns.all() as RunRow[]).map(toRun);
  }

  /** Sets the status; a note given (string or null) replaces the run's note, an omitted one keeps it. */
  setRunStatus(id: number, status: RunStatus, note?: string | null): void {
    if (!RUN_STATUSES.includes(status)) throw new RangeError(`unknown run status '${status}'`);
    const r =
      note === undefined ? this.stmt.setStatus.run(status, now(), id) : this.stmt.setStatusNote.run(status, note, now(), id);
    if (r.changes === 0) throw new Error(`no run ${id}`);
  }

  /**
   * Breeds a run for more generations: only `generations` changes, and nothing a creature is scored
   * by depends on it (θ's schedule has its own `fitness.plannedGenerations`), so the extended run
   * holds what a run created with the larger count would, creature for creature.
   */
  extendRun(id: number, generations: number): RunRecord {
    const run = this.getRun(id);
    if (!run) throw new Error(`no run ${id}`);
    const refused = this.extensionRefusal(run, generations);
    if (refused) throw new ExtensionRefused(refused);
    const params = evolutionParamsSchema.parse({ ...run.params, generations });
    this.stmt.setParams.run(JSON.stringify(params), now(), id);
    return this.getRun(id)!;
  }

  /**
   * Why `run` cannot be bred on to `generations` (the rules of extendRun), or null when it can: for a
   * caller that must refuse before it changes anything else (the server checks its capacity between
   * this and extendRun). A gallery run keeps only some creatures of each generation, too few to breed
   * the next one from (bred on, it would fail and lose its note).
   */
  extensionRefusal(run: RunRecord, generations: number): ExtensionRefusal | null {
    const last = this.generationStats(run.id).filter((s) => s.complete).at(-1);
    const held = last ? this.countCreatures(run.id, last.generation) : 0;
    if (last && held < run.params.population) {
      return { reason: 'excerpt', message: `run ${run.id} holds only ${held} of generation ${last.generation}'s ${run.params.population} creatures (an excerpt, as gallery runs are): it cannot be bred further` };
    }
    if (!Number.isInteger(generations) || generations <= run.params.generations) {
      return { reason: 'generations', message: `generations must be more than run ${run.id}'s ${run.params.generations}, got ${generations}` };
    }
    if (run.params.population * generations > MAX_RUN_CREATURES) {
      return {
        reason: 'generations',
        message: `generations: population × generations must not exceed ${MAX_RUN_CREATURES.toLocaleString('en')} (got ${run.params.population} × ${generations})`,
      };
    }
    return null;
  }

  /** Deletes a run with its creatures and statistics. */
  deleteRun(id: number): void {
    this.stmt.deleteRun.run(id);
  }

  /**
   * Archives one creature in its own transaction and returns its id.
   * Idempotent on (runId, generation, index): if that creature is already
   * there (e.g. a resumed run re-evaluating it), its id is returned and
   * nothing is changed.
   */
  insertCreature(c: CreatureInput): number {
    return this.insertTx(c);
  }

  private insertLocked(c: CreatureInput): number {
    const existing = this.stmt.creatureId.get(c.runId, c.generation, c.index) as number | undefined;
    if (existing !== undefined) return existing;
    checkInt('generation', c.generation);
    checkInt('index', c.index);
    for (const k of ['steps', 'limbs', 'tries'] as const) checkInt(k, c[k]);
    for (const k of ['fitness', 'area', 'damage', 'simSeconds', 'geneShareA'] as const) checkFinite(k, c[k]);
    for (const [k, v] of Object.entries(c.gait)) checkFinite(`gait.${k}`, v);
    for (const p of [c.parentA, c.parentB]) {
      if (p === null) continue;
      const key = this.stmt.creatureKey.get(p) as { run_id: number; generation: number } | undefined;
      if (!key || key.run_id !== c.runId || key.generation >= c.generation) {
        throw new Error(
          `creature (run ${c.runId}, generation ${c.generation}, index ${c.index}): parent ${p} is not an earlier creature of the same run`,
        );
      }
    }
    if (!this.stmt.touchRun.run(now(), c.runId).changes) throw new Error(`no run ${c.runId}`);
    const genome = parseGenome(c.genome); // never archive a genome that could not be read back
    const g = c.gait;
    return Number(
      this.stmt.insertCreature.run({
        run_id: c.runId,
        generation: c.generation,
        idx: c.index,
        genome: deflateRawSync(encodeGenome(genome), { level: 9 }),
        fitness: c.fitness,
        area: c.area,
        damage: c.damage,
        steps: c.steps,
        sim_seconds: c.simSeconds,
        limbs: c.limbs,
        head_above: g.headAboveFraction,
        limbs_touched: g.limbsTouched,
        two_limb_support: g.twoLimbSupportFraction,
        head_speed: g.headSpeed,
        distance: g.distance,
        head_height: g.meanHeadHeightRatio,
        flags: JSON.stringify(c.flags),
        notes: JSON.stringify(c.notes),
        parent_a: c.parentA,
        parent_b: c.parentB,
        operator: c.operator,
        elite: c.elite ? 1 : 0,
        gene_share_a: c.geneShareA,
        tries: c.tries,
      }).lastInsertRowid,
    );
  }

  getCreature(id: number): CreatureRecord | null {
    const row = this.stmt.getCreature.get(id) as CreatureRow | undefined;
    return row ? toCreature(row) : null;
  }

  creatureAt(runId: number, generation: number, index: number): CreatureRecord | null {
    const row = this.stmt.creatureAt.get(runId, generation, index) as CreatureRow | undefined;
    return row ? toCreature(row) : null;
  }

  /** Ordered by index. */
  creaturesOf(runId: number, generation: number): CreatureRecord[] {
    return (this.stmt.creaturesOf.all(runId, generation) as CreatureRow[]).map(toCreature);
  }

  countCreatures(runId: number, generation?: number): number {
    return (
      generation === undefined ? this.stmt.countRun.get(runId) : this.stmt.countGeneration.get(runId, generation)
    ) as number;
  }

  /**
   * A page of a run's creatures. Sorted by `sort` (default 'generation') in
   * `order` (default 'asc'), ties broken by generation then index ascending
   * so pages are stable; no limit unless one is given.
   */
  queryCreatures(runId: number, q: CreatureQuery = {}): CreatureRecord[] {
    return (this.queryRows(runId, q, '*') as CreatureRow[]).map(toCreature);
  }

  /**
   * queryCreatures without the genomes, for list pages: the genome blob is not
   * even read, let alone inflated, parsed and validated (that was most of the
   * time a page took, all of it on the server's one thread).
   */
  queryCreatureSummaries(runId: number, q: CreatureQuery = {}): CreatureSummary[] {
    return (this.queryRows(runId, q, SUMMARY_COLUMNS) as Omit<CreatureRow, 'genome'>[]).map(toCreatureSummary);
  }

  private queryRows(runId: number, q: CreatureQuery, columns: string): unknown[] {
    const where = ['run_id = @runId'];
    const args: Record<string, number> = { runId };
    const filters = [
      ['generation', 'generation ='],
      ['minFitness', 'fitness >='],
      ['maxFitness', 'fitness <='],
    ] as const;
    for (const [key, test] of filters) {
      const v = q[key];
      if (v === undefined) continue;
      checkFinite(key, v);
      where.push(`${test} @${key}`);
      args[key] = v;
    }
    const column = SORT_COLUMNS[q.sort ?? 'generation'];
    const order = q.order ?? 'asc';
    if (!column) throw new RangeError(`unknown sort '${q.sort}'`);
    if (order !== 'asc' && order !== 'desc') throw new RangeError(`unknown order '${q.order}'`);
    checkInt('limit', q.limit ?? 0);
    checkInt('offset', q.offset ?? 0);
    args.limit = q.limit ?? -1; // -1: no limit
    args.offset = q.offset ?? 0;
    const tie = column === 'generation' ? 'idx' : column === 'idx' ? 'generation' : 'generation, idx';
    // only the shape of the query varies (a few dozen shapes), so caching by text stays small
    const sql = `SELECT ${columns} FROM creatures WHERE ${where.join(' AND ')} ORDER BY ${column} ${order}, ${tie} LIMIT @limit OFFSET @offset`;
    let stmt = this.queryCache.get(sql);
    if (!stmt) this.queryCache.set(sql, (stmt = this.db.prepare(sql)));
    return stmt.all(args);
  }

  /** Upsert on (runId, generation). */
  putGenerationStats(s: Omit<GenerationStats, 'updatedAt'>): void {
    this.stmt.putStats.run({
      run_id: s.runId,
      generation: s.generation,
      evaluated: s.evaluated,
      mean: s.mean,
      sd: s.sd,
      best: s.best,
      best_creature_id: s.bestCreatureId,
      beta: s.beta,
      screening_tries: s.screeningTries,
      screening_mean: s.screeningMean,
      screening_sd: s.screeningSd,
      complete: s.complete ? 1 : 0,
      updated_at: now(),
    });
  }

  /** Ordered by generation. */
  /** How many generations of the run are complete (the progress line's "N of G generations done"). */
  completeGenerations(runId: number): number {
    return (this.stmt.completeGenerations.get(runId) as { n: number }).n;
  }

  generationStats(runId: number): GenerationStats[] {
    return (this.stmt.stats.all(runId) as GenerationRow[]).map((r) => ({
      runId: r.run_id,
      generation: r.generation,
      evaluated: r.evaluated,
      mean: r.mean,
      sd: r.sd,
      best: r.best,
      bestCreatureId: r.best_creature_id,
      beta: r.beta,
      screeningTries: r.screening_tries,
      screeningMean: r.screening_mean,
      screeningSd: r.screening_sd,
      complete: r.complete === 1,
      updatedAt: r.updated_at,
    }));
  }

  /**
   * Records generation-0 screening try number tryIndex (0-based, in try
   * order). Only running aggregates are kept, not a row per try: screening
   * may take millions of tries. Idempotent like insertCreature: a try already
   * counted is ignored; skipping one is an error. Flagged tries are counted
   * but left out of the mean and sd (their score is not a real fitness).
   */
  addScreeningTry(runId: number, tryIndex: number, fitness: number, flagged: boolean): void {
    checkInt('tryIndex', tryIndex);
    checkFinite('fitness', fitness);
    this.transaction(() => {
      const s = (this.stmt.getScreening.get(runId) as ScreeningRow | undefined) ?? { tries: 0, flagged: 0, mean: 0, m2: 0 };
      if (tryIndex < s.tries) return;
      if (tryIndex > s.tries) throw new Error(`run ${runId}: screening try ${tryIndex} recorded before try ${s.tries}`);
      s.tries++;
      if (flagged) s.flagged++;
      else {
        // Welford's update: stable where sum and sum of squares would cancel
        const n = s.tries - s.flagged;
        const d = fitness - s.mean;
        s.mean += d / n;
        s.m2 += d * (fitness - s.mean);
      }
      this.stmt.putScreening.run({ runId, ...s });
    });
  }

  /** The raw screening aggregates (to copy a run exactly), null when the run has no screening row. */
  screeningAggregate(runId: number): ScreeningAggregate | null {
    return (this.stmt.getScreening.get(runId) as ScreeningRow | undefined) ?? null;
  }

  /** Sets the screening aggregates wholesale: for copying a run (a gallery import), not for screening itself. */
  putScreeningAggregate(runId: number, s: ScreeningAggregate): void {
    checkInt('tries', s.tries);
    checkInt('flagged', s.flagged);
    if (s.flagged > s.tries) throw new RangeError(`flagged (${s.flagged}) must not exceed tries (${s.tries})`);
    checkFinite('mean', s.mean);
    checkFinite('m2', s.m2);
    this.stmt.putScreening.run({ runId, tries: s.tries, flagged: s.flagged, mean: s.mean, m2: s.m2 });
  }

  /** A value of the meta table (schema version 2), null when the key is not set. */
  getMeta(key: string): string | null {
    return (this.stmt.getMeta.get(key) as string | undefined) ?? null;
  }

  setMeta(key: string, value: string): void {
    this.stmt.putMeta.run(key, value, now());
  }

  /** Meta rows whose key starts with prefix, by key. */
  listMeta(prefix: string): { key: string; value: string; updatedAt: string }[] {
    // substr rather than LIKE, so that % and _ in the prefix are plain characters
    return (this.stmt.listMeta.all(prefix.length, prefix) as { key: string; value: string; updated_at: string }[]).map((r) => ({
      key: r.key,
      value: r.value,
      updatedAt: r.updated_at,
    }));
  }

  /** Screening tries recorded so far (the next try's index). */
  screeningCount(runId: number): number {
    return (this.stmt.getScreening.get(runId) as ScreeningRow | undefined)?.tries ?? 0;
  }

  /** Tries made, flagged ones among them, and the population mean and sd of the unflagged tries' fitness (0 when none). */
  screeningStats(runId: number): { tries: number; flagged: number; mean: number; sd: number } {
    const s = this.stmt.getScreening.get(runId) as ScreeningRow | undefined;
    if (!s) return { tries: 0, flagged: 0, mean: 0, sd: 0 };
    const n = s.tries - s.flagged;
    return { tries: s.tries, flagged: s.flagged, mean: s.mean, sd: n > 0 ? Math.sqrt(s.m2 / n) : 0 };
  }

  /**
   * Runs fn in one transaction (write lock taken up front), so several writes
   * land together or not at all; insertCreature and addScreeningTry inside it
   * become savepoints of it.
   */
  transaction<T>(fn: () => T): T {
    return this.db.transaction(fn).immediate();
  }

  /** Light rows for genealogy (no genomes), ordered by generation, index. */
  pedigree(runId: number): PedigreeRow[] {
    return (this.stmt.pedigree.all(runId) as CreatureRow[]).map((r) => ({
      id: r.id,
      generation: r.generation,
      index: r.idx,
      fitness: r.fitness,
      parentA: r.parent_a,
      parentB: r.parent_b,
      operator: r.operator,
      elite: r.elite === 1,
      geneShareA: r.gene_share_a,
    }));
  }

  /**
   * Every creature of a run, ordered by generation, index (for export). Reads
   * in pages rather than holding one statement open, so the connection stays
   * usable between items and no read snapshot pins the WAL during a long export.
   */
  *iterateCreatures(runId: number): IterableIterator<CreatureRecord> {
    let generation = -1;
    let idx = -1;
    for (;;) {
      const rows = this.stmt.iteratePage.all(runId, generation, idx) as CreatureRow[];
      for (const row of rows) yield toCreature(row);
      if (rows.length < ITERATE_PAGE) return;
      ({ generation, idx } = rows[rows.length - 1]);
    }
  }

  /** PRAGMA integrity_check: 'ok', or the problems found, one a line. */
  integrityCheck(): string {
    return (this.db.pragma('integrity_check') as { integrity_check: string }[]).map((r) => r.integrity_check).join('\n');
  }

  /**
   * Average bytes per creature: the pages of the creatures table and its
   * indexes (from dbstat when SQLite has it, else the whole file) over the
   * number of creatures. Pages are shared between runs, so the figure is
   * archive-wide; runId only selects which creatures are counted.
   */
  storageStats(runId?: number): { creatures: number; bytesPerCreature: number } {
    const all = this.stmt.countAll.get() as number;
    const creatures = runId === undefined ? all : this.countCreatures(runId);
    if (this.dbstat === undefined) {
      try {
        this.dbstat = this.db
          .prepare(`SELECT COALESCE(SUM(pgsize), 0) FROM dbstat WHERE name IN (SELECT name FROM sqlite_schema WHERE tbl_name = 'creatures')`)
          .pluck();
      } catch {
        this.dbstat = null; // this SQLite build has no dbstat table
      }
    }
    const bytes = this.dbstat
      ? (this.dbstat.get() as number)
      : (this.db.pragma('page_count', { simple: true }) as number) * (this.db.pragma('page_size', { simple: true }) as number);
    return { creatures, bytesPerCreature: all ? bytes / all : 0 };
  }
}

/** Every fixed statement, prepared once per connection. */
function prepareStatements(db: Database.Database) {
  return {
    insertRun: db.prepare(
      `INSERT INTO runs (preset, seed, params, status, note, created_at, updated_at) VALUES (?, ?, ?, 'running', NULL, ?, ?)`,
    ),
    getRun: db.prepare(`${RUN_SELECT} WHERE r.id = ?`),
    listRuns: db.prepare(`${RUN_SELECT} ORDER BY r.id DESC`),
    setStatus: db.prepare(`UPDATE runs SET status = ?, updated_at = ? WHERE id = ?`),
    setStatusNote: db.prepare(`UPDATE runs SET status = ?, note = ?, updated_at = ? WHERE id = ?`),
    touchRun: db.prepare(`UPDATE runs SET updated_at = ? WHERE id = ?`),
    setParams: db.prepare(`UPDATE runs SET params = ?, updated_at = ? WHERE id = ?`),
    deleteRun: db.prepare(`DELETE FROM runs WHERE id = ?`),
    insertCreature: db.prepare(
      `INSERT INTO creatures (run_id, generation, idx, genome, fitness, area, damage, steps, sim_seconds, limbs,
         head_above, limbs_touched, two_limb_support, head_speed, distance, head_height,
         flags, notes, parent_a, parent_b, operator, elite, gene_share_a, tries)
       VALUES (@run_id, @generation, @idx, @genome, @fitness, @area, @damage, @steps, @sim_seconds, @limbs,
         @head_above, @limbs_touched, @two_limb_support, @head_speed, @distance, @head_height,
         @flags, @notes, @parent_a, @parent_b, @operator, @elite, @gene_share_a, @tries)`,
    ),
    creatureId: db.prepare(`SELECT id FROM creatures WHERE run_id = ? AND generation = ? AND idx = ?`).pluck(),
    creatureKey: db.prepare(`SELECT run_id, generation FROM creatures WHERE id = ?`),
    getCreature: db.prepare(`SELECT * FROM creatures WHERE id = ?`),
    creatureAt: db.prepare(`SELECT * FROM creatures WHERE run_id = ? AND generation = ? AND idx = ?`),
    creaturesOf: db.prepare(`SELECT * FROM creatures WHERE run_id = ? AND generation = ? ORDER BY idx`),
    countRun: db.prepare(`SELECT COUNT(*) FROM creatures WHERE run_id = ?`).pluck(),
    countGeneration: db.prepare(`SELECT COUNT(*) FROM creatures WHERE run_id = ? AND generation = ?`).pluck(),
    countAll: db.prepare(`SELECT COUNT(*) FROM creatures`).pluck(),
    // keyset pagination on the UNIQUE (run_id, generation, idx) index
    iteratePage: db.prepare(
      `SELECT * FROM creatures WHERE run_id = ? AND (generation, idx) > (?, ?) ORDER BY generation, idx LIMIT ${ITERATE_PAGE}`,
    ),
    pedigree: db.prepare(
      `SELECT id, generation, idx, fitness, parent_a, parent_b, operator, elite, gene_share_a
       FROM creatures WHERE run_id = ? ORDER BY generation, idx`,
    ),
    putStats: db.prepare(
      `INSERT INTO generations (run_id, generation, evaluated, mean, sd, best, best_creature_id, beta,
         screening_tries, screening_mean, screening_sd, complete, updated_at)
       VALUES (@run_id, @generation, @evaluated, @mean, @sd, @best, @best_creature_id, @beta,
         @screening_tries, @screening_mean, @screening_sd, @complete, @updated_at)
       ON CONFLICT (run_id, generation) DO UPDATE SET
         evaluated = excluded.evaluated, mean = excluded.mean, sd = excluded.sd, best = excluded.best,
         best_creature_id = excluded.best_creature_id, beta = excluded.beta,
         screening_tries = excluded.screening_tries, screening_mean = excluded.screening_mean,
         screening_sd = excluded.screening_sd, complete = excluded.complete, updated_at = excluded.updated_at`,
    ),
    stats: db.prepare(`SELECT * FROM generations WHERE run_id = ? ORDER BY generation`),
    completeGenerations: db.prepare(`SELECT COUNT(*) AS n FROM generations WHERE run_id = ? AND complete = 1`),
    getScreening: db.prepare(`SELECT tries, flagged, mean, m2 FROM screening WHERE run_id = ?`),
    putScreening: db.prepare(
      `INSERT INTO screening (run_id, tries, flagged, mean, m2) VALUES (@runId, @tries, @flagged, @mean, @m2)
       ON CONFLICT (run_id) DO UPDATE SET tries = excluded.tries, flagged = excluded.flagged, mean = excluded.mean, m2 = excluded.m2`,
    ),
    getMeta: db.prepare(`SELECT value FROM meta WHERE key = ?`).pluck(),
    putMeta: db.prepare(
      `INSERT INTO meta (key, value, updated_at) VALUES (?, ?, ?)
       ON CONFLICT (key) DO UPDATE SET value = excluded.value, updated_at = excluded.updated_at`,
    ),
    listMeta: db.prepare(`SELECT key, value, updated_at FROM meta WHERE substr(key, 1, ?) = ? ORDER BY key`),
  };
}

function migrate(db: Database.Database, path: string): void {
  db.exec(`CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, applied_at TEXT NOT NULL)`);
  const current = () => db.prepare(`SELECT COALESCE(MAX(version), 0) FROM schema_migrations`).pluck().get() as number;
  const found = current();
  if (found > SCHEMA_VERSION) {
    throw new Error(
      `archive ${path} has schema version ${found}, newer than this program knows (${SCHEMA_VERSION}): use a newer version of the program`,
    );
  }
  for (const m of MIGRATIONS) {
    // IMMEDIATE and a re-check inside, so two processes opening a new file apply each migration once
    db.transaction(() => {
      if (current() >= m.version) return;
      db.exec(m.sql);
      db.prepare(`INSERT INTO schema_migrations (version, applied_at) VALUES (?, ?)`).run(m.version, now());
    }).immediate();
  }
}

function toRun(r: RunRow): RunRecord {
  return {
    id: r.id,
    preset: r.preset,
    seed: r.seed,
    params: runParams(r),
    status: r.status,
    generation: r.generation,
    createdAt: r.created_at,
    updatedAt: r.updated_at,
    note: r.note,
  };
}

function runParams(r: RunRow): EvolutionParams {
  const p = evolutionParamsSchema.safeParse(JSON.parse(r.params));
  if (p.success) return p.data;
  const i = p.error.issues[0];
  throw new Error(`run ${r.id}'s parameters are corrupt: ${[...i.path].map(String).join('.') || '(parameters)'}: ${i.message}`, { cause: p.error });
}

function corrupt(r: Omit<CreatureRow, 'genome'>, e: unknown): Error {
  return new Error(`creature ${r.id} (run ${r.run_id}, generation ${r.generation}, index ${r.idx}) is corrupt: ${(e as Error).message}`, { cause: e });
}

function toCreature(r: CreatureRow): CreatureRecord {
  let genome: Genome;
  try {
    genome = parseGenome(JSON.parse(inflateRawSync(r.genome).toString('utf8')));
  } catch (e) {
    throw corrupt(r, e);
  }
  const { runId, ...rest } = toCreatureSummary(r);
  return { runId, ...rest, genome };
}

function toCreatureSummary(r: Omit<CreatureRow, 'genome'>): CreatureSummary {
  let flags: string[];
  let notes: string[];
  try {
    flags = JSON.parse(r.flags) as string[];
    notes = JSON.parse(r.notes) as string[];
  } catch (e) {
    throw corrupt(r, e);
  }
  return {
    id: r.id,
    runId: r.run_id,
    generation: r.generation,
    index: r.idx,
    fitness: r.fitness,
    area: r.area,
    damage: r.damage,
    steps: r.steps,
    simSeconds: r.sim_seconds,
    limbs: r.limbs,
    gait: {
      headAboveFraction: r.head_above,
      limbsTouched: r.limbs_touched,
      twoLimbSupportFraction: r.two_limb_support,
      headSpeed: r.head_speed,
      distance: r.distance,
      meanHeadHeightRatio: r.head_height,
    },
    flags,
    notes,
    parentA: r.parent_a,
    parentB: r.parent_b,
    operator: r.operator,
    elite: r.elite === 1,
    geneShareA: r.gene_share_a,
    tries: r.tries,
  };
}
