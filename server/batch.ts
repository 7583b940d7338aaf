/**
 * One Evaluator.map() call: the part every evaluator shares. onResult calls
 * run one after another; one that throws is not followed by another, stops
 * the batch and becomes map()'s rejection; an abort stops the batch too.
 * Which jobs are still outstanding is each evaluator's own business (a count
 * in the local pool, job ids in the queue): it calls finish() once none is,
 * and map() settles after the last onResult has returned.
 */
import type { EvalOutcome } from './evaluator.ts';

export interface BatchHooks {
  /** The batch stopped (abort, or onResult threw): drop its jobs that have not started. */
  stop: () => void;
  /** map() is about to settle: forget the batch. */
  settled: () => void;
}

export class Batch {
  /** Aborted, broken or closed: no job of it starts any more. */
  stopped = false;
  readonly promise: Promise<void>;
  private delivered: Promise<void> = Promise.resolve();
  /** Why map() will reject, if it will. */
  private error: { reason: unknown } | null = null;
  /** onResult threw: it is not called again. */
  private quiet = false;
  private finished = false;
  private resolve!: () => void;
  private reject!: (reason: unknown) => void;
  private readonly onAbort = () => this.stop();

  constructor(
    private readonly onResult: (o: EvalOutcome) => void | Promise<void>,
    private readonly signal: AbortSignal | undefined,
    private readonly hooks: BatchHooks,
  ) {
    this.promise = new Promise<void>((resolve, reject) => {
      this.resolve = resolve;
      this.reject = reject;
    });
    signal?.addEventListener('abort', this.onAbort, { once: true });
  }

  /** Queues outcome's onResult call behind the earlier ones. */
  deliver(outcome: EvalOutcome): void {
    this.delivered = this.delivered
      .then(() => (this.quiet ? undefined : this.onResult(outcome)))
      .catch((e: unknown) => {
        this.quiet = true;
        this.error ??= { reason: e };
        this.stop();
      });
  }

  stop(): void {
    if (this.stopped) return;
    this.stopped = true;
    this.hooks.stop();
  }

  /** The evaluator closed under the batch: map() rejects (with an onResult error if there was one first). */
  abandon(reason: Error): void {
    this.stopped = true;
    this.error ??= { reason };
  }

  /** No job is outstanding: settle map() once every onResult has returned. */
  finish(): void {
    if (this.finished) return;
    this.finished = true;
    void this.delivered.then(() => {
      this.hooks.settled();
      this.signal?.removeEventListener('abort', this.onAbort);
      if (this.error) this.reject(this.error.reason);
      else this.resolve();
    });
  }
}
