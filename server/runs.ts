/**
 * Runs belong to the server, not to a page: the RunManager starts, pauses,
 * resumes, extends and stops evolutions in this process (one shared evaluator), and
 * keeps a short numbered event log per run for Server-Sent Events.
 */
import { EventEmitter } from 'node:events';
import { z } from 'zod';
import type { Archive, RunRecord } from './archive.ts';
import { DomainError } from './errors.ts';
import type { Evaluator } from './evaluator.ts';
import { engineMissingFor } from './node-engine.ts';
import { evolve, type Progress } from './evolve.ts';
import type { Kernel } from '../shared/kernel.ts';
import { type CreateRunRequest, MAX_RUN_CREATURES } from '../shared/api.ts';
import { type EvolutionParams, evolutionParamsSchema, presetParams } from '../shared/evolution.ts';
import { withApiFields } from '../shared/run-params.ts';

export type RunEventName = 'status' | 'progress' | 'generation';

export interface RunEvent {
  /**
   * Increasing across the whole server and across restarts (they start from
   * the clock: 1000 × ms since 1970), so an SSE client resumes with
   * Last-Event-ID even after the server was restarted.
   */
  readonly id: number;
  readonly runId: number;
  readonly event: RunEventName;
  readonly data: unknown;
}

export type RunView = RunRecord & { generationsDone: number; active: boolean; progress: Progress | null };

export interface RunSnapshot {
  runId: number;
  status: RunRecord['status'];
  generation: number;
  active: boolean;
  progress: Progress | null;
  lastEventId: number;
  missed: boolean;
}

/** Events kept per run for Last-Event-ID resumption. */
export const LOG_SIZE = 5000;
/** How long pause and stop wait for the creatures in flight before answering (ms). */
const SETTLE_MS = 10_000;

/** Turns a validated POST /api/runs body into the run's full parameter set; throws an 'invalid' DomainError naming the field when they do not fit together. */
export function paramsFromRequest(r: CreateRunRequest): EvolutionParams {
  const base = presetParams(r.preset, {}, r.world ?? 'metric');
  // The request schema checks the fields given; the preset fills in the rest,
  // so the combination is checked here (e.g. elite from the preset ≥ population given).
  let params: EvolutionParams;
  try {
    params = evolutionParamsSchema.parse(withApiFields(base, r));
  } catch (e) {
    if (!(e instanceof z.ZodError)) throw e;
    const issue = e.issues[0];
    const field = issue.path.length ? String(issue.path[issue.path.length - 1]) : undefined;
    const detail = field === 'elite' ? ` (elite ${r.elite ?? base.elite}, population ${r.population ?? base.population})` : '';
    throw new DomainError('invalid', `${field ? `${field}: ` : ''}${issue.message}${detail} with preset "${r.preset}"`, field);
  }
  if (params.population * params.generations > MAX_RUN_CREATURES) {
    throw new DomainError(
      'invalid',
      `generations: population × generations must not exceed ${MAX_RUN_CREATURES.toLocaleString('en')} (got ${params.population} × ${params.generations} with preset "${r.preset}")`,
      'generations',
    );
  }
  return params;
}

interface Active {
  controller: AbortController;
  done: Promise<void>;
  /** Asked to stop (not just pause). */
  stopping: boolean;
}

export interface RunManagerOptions {
  /** Runs evolving at once (default 4); creating or resuming more is a 'busy' DomainError. */
  maxActive?: number;
}

/** A run whose engine this machine lacks (ODE not built) would score every creature 0: refused, saying how to build it. */
function checkEngine(params: EvolutionParams): void {
  const missing = engineMissingFor(params.sim);
  if (missing) throw new DomainError('conflict', missing, 'engine');
}

export class RunManager {
  private readonly active = new Map<number, Active>();
  private readonly logs = new Map<number, RunEvent[]>();
  /** Runs whose log dropped old events: the id of the last one dropped. */
  private readonly dropped = new Map<number, number>();
  private readonly latestProgress = new Map<number, Progress>();
  private nextId: number;
  /** The first id of this process: a client's Last-Event-ID below it comes from an earlier server. */
  private readonly firstId: number;
  private readonly emitter = new EventEmitter();
  private closed = false;
  readonly maxActive: number;

  constructor(
    private readonly archive: Archive,
    private readonly evaluator: Evaluator,
    private readonly kernel: Kernel,
    opts: RunManagerOptions = {},
  ) {
    this.emitter.setMaxListeners(0);
    this.nextId = Date.now() * 1000 + 1;
    this.firstId = this.nextId;
    this.maxActive = opts.maxActive ?? 4;
  }

  /** Restarts the runs that were running when the server last stopped. */
  resumeInterrupted(): number[] {
    const ids = this.archive
      .listRuns()
      .filter((r) => r.status === 'running')
      .map((r) => r.id)
      .reverse(); // oldest first
    const launched: number[] = [];
    for (const id of ids) {
      // a run whose engine this machine lacks is left paused, saying why, rather than scoring every creature 0
      const missing = engineMissingFor(this.archive.getRun(id)!.params.sim);
      if (missing) {
        this.archive.setRunStatus(id, 'paused', missing);
        continue;
      }
      this.launch(id);
      launched.push(id);
    }
    return launched;
  }

  create(req: CreateRunRequest): RunRecord {
    const params = paramsFromRequest(req);
    checkEngine(params);
    this.checkCapacity();
    const run = this.archive.createRun({ preset: req.preset, seed: req.seed ?? 1, params });
    this.launch(run.id);
    return this.archive.getRun(run.id)!;
  }

  isActive(runId: number): boolean {
    return this.active.has(runId);
  }

  /** The last progress event of a run evolving in this process, if any. */
  progressOf(runId: number): Progress | null {
    return this.active.has(runId) ? (this.latestProgress.get(runId) ?? null) : null;
  }

  /** The run as the API shows it: the archive's record, and whether (and how far) it is evolving here. */
  view(run: RunRecord): RunView {
    return { ...run, generationsDone: this.archive.completeGenerations(run.id), active: this.isActive(run.id), progress: this.progressOf(run.id) };
  }

  /** Where the run stands now, for an event stream to start from (`missed`: from eventsSince). */
  snapshot(runId: number, missed: boolean): RunSnapshot {
    const now = this.get(runId);
    return {
      runId,
      status: now.status,
      generation: now.generation,
      active: this.isActive(runId),
      progress: this.progressOf(runId),
      lastEventId: this.lastEventId,
      missed,
    };
  }

  /** Asks the run to pause, then waits (a few seconds at most) for the creatures in flight. */
  async pause(runId: number): Promise<RunRecord> {
    const run = this.get(runId);
    const a = this.active.get(runId);
    if (!a) {
      if (run.status === 'paused') return run;
      if (run.status === 'running') {
        // left "running" by an earlier server and not resumed by this one (resume: false)
        this.archive.setRunStatus(runId, 'paused');
        this.publish(runId, 'status', { status: 'paused' });
        return this.archive.getRun(runId)!;
      }
      throw new DomainError('conflict', `run ${runId} is ${run.status}, not running: only a running run can be paused`);
    }
    a.controller.abort();
    await settle(a.done);
    return this.archive.getRun(runId)!;
  }

  async resume(runId: number): Promise<RunRecord> {
    const run = this.get(runId);
    const a = this.active.get(runId);
    if (a && !a.controller.signal.aborted) return run;
    if (a?.stopping) throw new DomainError('conflict', `run ${runId} is stopping and cannot be resumed`);
    if (!a && run.status !== 'paused' && run.status !== 'running' && run.status !== 'failed') {
      throw new DomainError('conflict', `run ${runId} is ${run.status} and cannot be resumed (only paused or failed runs can)`);
    }
    // still pausing: let the creatures in flight finish, then start again, unless a stop came meanwhile
    if (a) {
      await a.done;
      if (a.stopping) throw new DomainError('conflict', `run ${runId} was stopped while it paused and cannot be resumed`);
      const now = this.archive.getRun(runId)!;
      if (now.status !== 'paused' && now.status !== 'running' && now.status !== 'failed') {
        throw new DomainError('conflict', `run ${runId} is ${now.status} and cannot be resumed (only paused or failed runs can)`);
      }
    }
    if (this.active.has(runId)) return this.archive.getRun(runId)!;
    checkEngine(run.params);
    this.checkCapacity();
    this.launch(runId);
    return this.archive.getRun(runId)!;
  }

  /**
   * Raises the run's generation count to `generations` and breeds it on, whatever it halted as
   * (paused, stopped, finished, failed): the run then holds what a run created with that count
   * would. Everything is checked before the archive changes, so a refusal leaves the run as it was.
   */
  extend(runId: number, generations: number): RunRecord {
    const run = this.get(runId);
    // launch() would not start it, and the raised count would leave it looking finished short of it
    if (this.closed) throw new DomainError('unavailable', `the server is shutting down: extend run ${runId} once it is up again`);
    const a = this.active.get(runId);
    // an evolution reads the count once, as it starts: raised under it, the run would end "finished" at the old count
    if (a) {
      const doing = a.stopping ? 'stopping' : a.controller.signal.aborted ? 'pausing' : 'evolving';
      throw new DomainError('conflict', `run ${runId} is ${doing}: ${doing === 'evolving' ? 'pause it first, then extend it' : 'wait until it has, then extend it'}`);
    }
    const refused = this.archive.extensionRefusal(run, generations);
    if (refused?.reason === 'excerpt') throw new DomainError('conflict', refused.message);
    if (refused) throw new DomainError('invalid', refused.message, 'generations');
    checkEngine(run.params);
    this.checkCapacity();
    this.archive.extendRun(runId, generations);
    this.launch(runId);
    return this.archive.getRun(runId)!;
  }

  async stop(runId: number): Promise<RunRecord> {
    const run = this.get(runId);
    const a = this.active.get(runId);
    if (a) {
      a.stopping = true;
      a.controller.abort();
      await settle(a.done);
    } else if (run.status === 'stopped') {
      return run;
    } else if (run.status === 'finished') {
      throw new DomainError('conflict', `run ${runId} is already finished`);
    } else {
      this.archive.setRunStatus(runId, 'stopped');
      this.publish(runId, 'status', { status: 'stopped' });
    }
    return this.archive.getRun(runId)!;
  }

  private checkCapacity(): void {
    if (this.active.size >= this.maxActive) {
      throw new DomainError('busy', `${this.active.size} runs are evolving already (at most ${this.maxActive} at once): pause or stop one first`);
    }
  }

  /** The run as archived; a 'not-found' DomainError naming `id` when there is none. */
  get(runId: number): RunRecord {
    const run = this.archive.getRun(runId);
    if (!run) throw new DomainError('not-found', `no run with id ${runId}`, 'id');
    return run;
  }

  private launch(runId: number): void {
    if (this.closed || this.active.has(runId)) return;
    const controller = new AbortController();
    const entry: Active = { controller, done: Promise.resolve(), stopping: false };
    this.active.set(runId, entry);
    this.latestProgress.delete(runId);
    this.archive.setRunStatus(runId, 'running', null);
    this.publish(runId, 'status', { status: 'running' });
    entry.done = (async () => {
      try {
        const s = await evolve({
          archive: this.archive,
          evaluator: this.evaluator,
          kernel: this.kernel,
          runId,
          signal: controller.signal,
          onProgress: (p: Progress) => {
            this.latestProgress.set(runId, p);
            this.publish(runId, p.phase === 'generation-done' ? 'generation' : 'progress', p);
          },
        });
        // a server shutting down leaves its runs "running", so the next start resumes them
        if (s.status === 'paused' && entry.stopping) this.archive.setRunStatus(runId, 'stopped');
        else if (s.status === 'paused' && this.closed) this.archive.setRunStatus(runId, 'running');
        this.active.delete(runId);
        const status = this.archive.getRun(runId)!.status;
        this.publish(runId, 'status', { status, generations: s.generations, best: s.best });
      } catch (e) {
        this.active.delete(runId);
        const message = (e as Error)?.message ?? String(e);
        // shutting down under a run is not its failure: it resumes on the next start
        if (this.closed) {
          this.archive.setRunStatus(runId, 'running');
          return;
        }
        console.error(`upright: run ${runId} failed:`, e);
        this.archive.setRunStatus(runId, 'failed', message);
        this.publish(runId, 'status', { status: 'failed', note: message });
      }
    })();
  }

  private publish(runId: number, event: RunEventName, data: unknown): void {
    const e: RunEvent = { id: this.nextId++, runId, event, data };
    let log = this.logs.get(runId);
    if (!log) this.logs.set(runId, (log = []));
    log.push(e);
    if (log.length > LOG_SIZE) {
      const cut = log.splice(0, log.length - LOG_SIZE);
      this.dropped.set(runId, cut[cut.length - 1].id);
    }
    this.emitter.emit('event', e);
  }

  /**
   * Events of a run after `afterId` still in its log (the log keeps the last
   * LOG_SIZE per run), and whether some that the client has not seen are
   * gone (`missed`: dropped from the log, or sent by an earlier server
   * process): then it should reload the run's state.
   */
  eventsSince(runId: number, afterId: number): { events: RunEvent[]; missed: boolean } {
    const log = this.logs.get(runId) ?? [];
    let lo = 0;
    let hi = log.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (log[mid].id <= afterId) lo = mid + 1;
      else hi = mid;
    }
    const missed = afterId > 0 && (afterId < (this.dropped.get(runId) ?? 0) || afterId < this.firstId);
    return { events: log.slice(lo), missed };
  }

  get lastEventId(): number {
    return this.nextId - 1;
  }

  subscribe(listener: (e: RunEvent) => void): () => void {
    this.emitter.on('event', listener);
    return () => this.emitter.off('event', listener);
  }

  /** Pauses every run (they stay "running" in the archive, so a restart resumes them) and waits for them. */
  async close(): Promise<void> {
    this.closed = true;
    const all = [...this.active.values()];
    for (const a of all) a.controller.abort();
    await Promise.all(all.map((a) => a.done));
  }
}

/** Waits for p, or SETTLE_MS, whichever is first. */
async function settle(p: Promise<void>): Promise<void> {
  let timer: NodeJS.Timeout | undefined;
  await Promise.race([p, new Promise<void>((r) => (timer = setTimeout(r, SETTLE_MS)))]);
  clearTimeout(timer);
}
