/**
 * A replay: the same fixed-step Simulation the workers run, plus the traces
 * the gait panel draws (per-limb ground contact, head height), recorded as
 * the simulation passes each step. It only reads the simulation between
 * steps; speed and scrubbing change how many steps run, never how.
 *
 * Scrubbing backwards re-simulates from the start: a Rapier snapshot would
 * not hold the C kernel's or the fitness accumulator's state, and starting
 * over is exact by construction. The recorded traces stay valid across a
 * restart because every replay of the same creature passes the same states.
 * The gait accumulator (shared/gait.ts) is fed the same way, once per state,
 * so its class is the one `trace` and the dashboard give.
 *
 * Timeline position p = the number of physics steps taken (stepIndex). The
 * evaluation's last call to step() scores the final state without stepping
 * physics, so "at the end" means finished, not merely stepIndex = totalSteps:
 * seeking to totalSteps makes that last call too.
 */
import type { Engine } from '../../shared/engine.ts';
import type { Genome } from '../../shared/genome.ts';
import type { EvaluationParams } from '../../shared/params.ts';
import { STATE_STRIDE } from '../../shared/kernel.ts';
import { type EvaluationResult, Simulation } from '../../shared/simulate.ts';
import { GaitAccumulator, type GaitSummary } from '../../shared/gait.ts';

export class Replay {
  sim: Simulation;
  readonly limbs: number;
  readonly totalSteps: number;
  readonly settleSteps: number;
  readonly dt: number;
  /** contacts[s * limbs + i]: limb i touched the ground in the state after s steps. */
  readonly contacts: Uint8Array;
  /** Head centre height (m) in the state after s steps. */
  readonly headHeight: Float64Array;
  /** The gait figures, fed every recorded state once. */
  readonly gait: GaitAccumulator;
  /** Highest step whose traces are recorded. */
  recorded = 0;
  /** Simulations built so far (1 + restarts), for tests and the HUD. */
  runs = 1;
  private ended = false;

  constructor(
    private readonly engine: Engine,
    readonly genome: Genome,
    readonly params: EvaluationParams,
  ) {
    // Throws InvalidBodyError for a body that fails the quality checks.
    this.sim = new Simulation(engine, genome, params);
    this.limbs = this.sim.body.limbs.length;
    this.totalSteps = this.sim.totalSteps;
    this.settleSteps = this.sim.settleSteps;
    this.dt = params.sim.dt;
    this.contacts = new Uint8Array((this.totalSteps + 1) * this.limbs);
    this.headHeight = new Float64Array(this.totalSteps + 1);
    this.gait = GaitAccumulator.for(this.sim);
    this.record();
  }

  get step(): number {
    return this.sim.stepIndex;
  }

  get finished(): boolean {
    return this.sim.finished;
  }

  get seconds(): number {
    return this.sim.simSeconds;
  }

  get totalSeconds(): number {
    return this.totalSteps * this.dt;
  }

  /** z0 of the fitness (head height when scoring starts), once the settle is over. */
  get z0(): number | null {
    // The accumulator reads z0 from the very state recorded at settleSteps, so this is the same number.
    return this.recorded >= this.settleSteps ? this.headHeight[this.settleSteps] : null;
  }

  /** (1 − δ)·z0, the head-height threshold of eq. 6. */
  get threshold(): number | null {
    const z0 = this.z0;
    return z0 === null ? null : (1 - this.params.fitness.delta) * z0;
  }

  private record(): void {
    const s = this.sim.stepIndex;
    if (s > this.recorded || s === 0) {
      this.contacts.set(this.sim.touching, s * this.limbs);
      this.headHeight[s] = this.sim.state[this.sim.headIndex * STATE_STRIDE + 1];
      this.gait.observe(this.sim); // once per state: it ignores one it has seen
      if (s > this.recorded) this.recorded = s;
    }
  }

  /** Runs up to n more steps (fewer at the end); returns how many physics steps ran. */
  advance(n: number): number {
    let done = 0;
    while (done < n && this.sim.step()) {
      done++;
      this.record();
    }
    return done;
  }

  /** Back to step 0 with a fresh simulation. */
  restart(): void {
    this.sim.dispose();
    this.sim = new Simulation(this.engine, this.genome, this.params);
    this.runs++;
    this.record();
  }

  /** Lands exactly on step `target` (clamped), re-simulating from the start when it lies behind. */
  seek(target: number): void {
    const t = this.clamp(target);
    // A finished replay ahead of t (a guard ended it early) stays where it is: there is nothing past it.
    if (t < this.step) this.restart();
    this.advance(t - this.step);
    this.finalizeAtEnd();
  }

  /** At totalSteps, the final scoring call; a no-op anywhere else. */
  finalizeAtEnd(): void {
    if (this.step >= this.totalSteps && !this.finished) this.sim.step();
  }

  clamp(target: number): number {
    return Math.max(0, Math.min(this.totalSteps, Math.round(target)));
  }

  /** Runs to the end of the evaluation. */
  finish(): EvaluationResult {
    while (this.sim.step()) this.record();
    return this.result();
  }

  result(): EvaluationResult {
    return this.sim.result();
  }

  /** Every state of the evaluation is recorded: the whole run, or up to where a guard ended it (remembered across restarts). */
  get complete(): boolean {
    if (this.sim.finished) this.ended = true;
    return this.ended || this.recorded >= this.totalSteps;
  }

  /** The gait figures over the states recorded so far, and their class (final once complete). */
  gaitSummary(): GaitSummary {
    return this.gait.summary();
  }

  dispose(): void {
    this.sim.dispose();
  }
}
