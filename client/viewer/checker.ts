/**
 * The replay's check, run ahead of the picture: a second Simulation of the
 * same creature, stepped in short slices between frames as fast as the page
 * allows, so the verdict does not wait for the drawing (at 1× on a software
 * renderer a 12.5 s creature once took 30 s to reach `verified`). The
 * simulation is deterministic, so this run ends on the very bits the
 * playback will; the playback's own end is checked again all the same.
 */
import type { Engine } from '../../shared/engine.ts';
import type { Genome } from '../../shared/genome.ts';
import type { EvaluationParams } from '../../shared/params.ts';
import { type EvaluationResult, Simulation } from '../../shared/simulate.ts';

/** Wall time of one slice (ms): short, so that frames and input come in between. */
const SLICE_MS = 12;
const CHUNK = 8;

export interface CheckProgress {
  /** Steps simulated of the total. */
  readonly done: number;
  readonly total: number;
  /** Seconds still to go at the rate so far; null until there is a rate. */
  readonly etaSeconds: number | null;
}

export class BackgroundCheck {
  private sim: Simulation | null;
  private readonly channel = new MessageChannel();
  private readonly t0: number;
  private cancelled = false;

  constructor(
    engine: Engine,
    genome: Genome,
    params: EvaluationParams,
    private readonly onProgress: (p: CheckProgress) => void,
    private readonly onDone: (result: EvaluationResult) => void,
    private readonly now: () => number = () => performance.now(),
  ) {
    this.t0 = now();
    this.sim = new Simulation(engine, genome, params);
    this.channel.port1.onmessage = () => this.slice();
    this.channel.port2.postMessage(0);
  }

  get running(): boolean {
    return this.sim !== null;
  }

  private slice(): void {
    const sim = this.sim;
    if (this.cancelled || !sim) return;
    const start = this.now();
    let more = true;
    while (more && this.now() - start < SLICE_MS) for (let i = 0; i < CHUNK && (more = sim.step()); i++);
    if (more) {
      const done = sim.stepIndex;
      const seconds = (this.now() - this.t0) / 1000;
      this.onProgress({ done, total: sim.totalSteps, etaSeconds: done > 0 && seconds > 0 ? ((sim.totalSteps - done) * seconds) / done : null });
      // a timer between slices, not another message: it lets frames be drawn and input be handled
      setTimeout(() => this.channel.port2.postMessage(0), 0);
      return;
    }
    const result = sim.result();
    this.dispose();
    this.onDone(result);
  }

  cancel(): void {
    this.cancelled = true;
    this.dispose();
  }

  private dispose(): void {
    this.sim?.dispose();
    this.sim = null;
    this.channel.port1.close();
  }
}
