/**
 * The frame loop. The simulation's step is fixed; speed only decides how
 * many steps run between two drawn frames: at speed s a frame that took Δt
 * of wall time owes s·Δt of simulated time, paid in whole steps (the
 * remainder carries to the next frame).
 *
 * "max" and seeking do not wait for frames: they step in short slices as
 * separate tasks between frames, so the simulation gets all the time the
 * drawing leaves (with a software renderer a frame can take a large part of a
 * second) while input and drawing still come in between slices. Seeking
 * lands exactly on its step.
 */
import type { Replay } from './replay.ts';

export const SPEEDS = [0.25, 0.5, 1, 2, 4, 8, 16, 'max'] as const;
export type Speed = (typeof SPEEDS)[number];

/** Wall time of one slice of stepping at "max" or while seeking (ms): short enough to keep the page answering. */
const SLICE_MS = 30;
/** Steps between clock reads inside a slice. */
const CHUNK = 8;
/** A longer frame (tab in the background, a debugger) is not caught up on. */
const MAX_FRAME_SECONDS = 0.1;

/** Runs fn as a new task soon: a message to oneself, which unlike setTimeout is not clamped to 4 ms. */
function postTask(): (fn: () => void) => void {
  const channel = new MessageChannel();
  const queue: (() => void)[] = [];
  channel.port1.onmessage = () => queue.shift()?.();
  return (fn) => {
    queue.push(fn);
    channel.port2.postMessage(0);
  };
}

export class Player {
  speed: Speed = 1;
  playing = false;
  private carry = 0;
  private last = -1;
  private seekTarget: number | null = null;
  private seekWaiters: (() => void)[] = [];
  private raf = 0;
  private stopped = false;
  private pumping = false;
  private schedule: ((fn: () => void) => void) | null;

  constructor(
    readonly replay: Replay,
    /** Called every animation frame, to draw the current state. */
    private readonly draw: () => void,
    private readonly now: () => number = () => performance.now(),
    schedule?: (fn: () => void) => void,
  ) {
    this.schedule = schedule ?? null;
  }

  get seeking(): boolean {
    return this.seekTarget !== null;
  }

  start(): void {
    const tick = (t: number) => {
      if (this.stopped) return;
      this.frame(t);
      this.raf = requestAnimationFrame(tick);
    };
    this.raf = requestAnimationFrame(tick);
  }

  stop(): void {
    this.stopped = true;
    cancelAnimationFrame(this.raf);
  }

  /** One animation frame at time t (ms): the steps it owes at a fixed speed, then a draw. */
  frame(t: number): void {
    const wall = this.last < 0 ? 0 : Math.min(MAX_FRAME_SECONDS, (t - this.last) / 1000);
    this.last = t;
    if (this.seekTarget === null && this.playing && this.speed !== 'max') this.playFor(wall);
    if (this.playing && this.replay.finished) this.playing = false;
    this.draw();
    this.kick();
  }

  private playFor(wall: number): void {
    this.carry += wall * (this.speed as number);
    const dt = this.replay.dt;
    // the epsilon keeps e.g. 3 × 0.01 s from being paid as 2 steps by rounding
    const n = Math.floor(this.carry / dt + 1e-9);
    this.carry -= n * dt;
    if (n > 0) this.replay.advance(n);
    this.replay.finalizeAtEnd();
    if (this.replay.finished) this.carry = 0;
  }

  /** Whether stepping runs in slices between frames right now. */
  private get sliced(): boolean {
    return this.seekTarget !== null || (this.playing && this.speed === 'max' && !this.replay.finished);
  }

  /** Schedules the next slice, once. */
  private kick(): void {
    if (this.pumping || this.stopped || !this.sliced) return;
    this.pumping = true;
    this.schedule ??= postTask();
    this.schedule(() => this.slice());
  }

  private slice(): void {
    this.pumping = false;
    if (this.stopped) return;
    if (this.seekTarget !== null) this.seekSlice();
    else if (this.playing && this.speed === 'max') {
      this.withinSlice(() => this.replay.advance(CHUNK) > 0);
      this.replay.finalizeAtEnd();
    }
    this.kick();
  }

  private withinSlice(work: () => boolean): void {
    const start = this.now();
    while (this.now() - start < SLICE_MS && work());
  }

  private seekSlice(): void {
    const target = this.seekTarget!;
    if (target < this.replay.step) this.replay.restart();
    this.withinSlice(() => this.replay.step < target && this.replay.advance(Math.min(CHUNK, target - this.replay.step)) > 0);
    if (this.replay.step >= target || this.replay.finished) {
      this.replay.finalizeAtEnd();
      this.seekTarget = null;
      this.carry = 0;
      this.release();
    }
  }

  private release(): void {
    for (const f of this.seekWaiters.splice(0)) f();
  }

  play(): void {
    if (this.replay.finished) this.restart();
    this.playing = true;
    this.kick();
  }

  pause(): void {
    this.playing = false;
  }

  toggle(): void {
    if (this.playing) this.pause();
    else this.play();
  }

  setSpeed(s: Speed): void {
    this.speed = s;
    this.carry = 0;
    this.kick();
  }

  /** One notch faster (+1) or slower (−1) along SPEEDS. */
  nudgeSpeed(dir: 1 | -1): void {
    const i = SPEEDS.indexOf(this.speed);
    this.setSpeed(SPEEDS[Math.max(0, Math.min(SPEEDS.length - 1, i + dir))]);
  }

  /** Goes to a step; resolves once the replay stands exactly on it (or on the end, if a guard ended it earlier). */
  seek(step: number): Promise<void> {
    this.seekTarget = this.replay.clamp(step);
    const landed = new Promise<void>((resolve) => this.seekWaiters.push(resolve));
    this.kick();
    return landed;
  }

  /** The step the replay is at or, while seeking, is heading for. */
  get position(): number {
    return this.seekTarget ?? this.replay.step;
  }

  /** Back to the start, playing (after the end too: a restart is to watch it again). */
  restart(): void {
    this.replay.restart();
    this.carry = 0;
    this.seekTarget = null;
    this.release();
    this.playing = true;
    this.kick();
  }

  /** Runs to the end at once (test hook). */
  finish(): void {
    this.seekTarget = null;
    this.replay.finish();
    this.playing = false;
    this.release();
    this.draw();
  }
}
