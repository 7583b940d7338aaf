/**
 * The creature viewer page: reads the route, loads the creature, replays it
 * in the same Simulation the workers ran, draws it, and checks the replayed
 * score against the recorded one. Any failure ends on a message in
 * data-testid="viewer-error", never a blank canvas.
 *
 * window.__viewer is a small hook for tests and benchmarks (drive the replay
 * without waiting on wall-clock playback).
 */
import './viewer.css';
import { byTestId } from '../common/dom.ts';
import { loadBrowserEngine } from '../common/engine.ts';
import { InvalidBodyError, type EvaluationResult } from '../../shared/simulate.ts';
import { CreatureScene } from './scene.ts';
import { FlatScene, type Stage, webglAvailable } from './flat-scene.ts';
import { Hud } from './hud.ts';
import { GaitPanel } from './gait-panel.ts';
import { Controls } from './controls.ts';
import { Player, type Speed } from './player.ts';
import { Replay } from './replay.ts';
import { parseRoute } from './routes.ts';
import { type CreatureSource, ViewerError, loadSource } from './source.ts';
import { renderInfo, wireShare } from './info.ts';
import { VerificationPanel } from './verification.ts';
import type { Verdict } from './verify.ts';
import { BackgroundCheck } from './checker.ts';

export interface ViewerHook {
  state: 'loading' | 'ready' | 'error';
  error: string | null;
  /** performance.now() when the first frame was drawn. */
  firstFrameMs: number | null;
  readonly frames: number;
  /** What draws the creature: 'webgl' (three.js), or '2d' where WebGL is missing. */
  readonly renderer: 'webgl' | '2d';
  readonly playing: boolean;
  readonly speed: Speed;
  readonly step: number;
  readonly totalSteps: number;
  readonly dt: number;
  readonly finished: boolean;
  /** The verdict (of the check run ahead of the picture, or of a replay that ended), 'replaying' before. */
  readonly status: Verdict | 'replaying';
  /** Simulations built so far (restarts and backward seeks each build one). */
  readonly runs: number;
  play(): void;
  pause(): void;
  setSpeed(s: Speed): void;
  seek(step: number): Promise<void>;
  restart(): void;
  /** Runs to the end now and returns the replayed score and verdict. */
  finish(): { fitness: number; area: number; damage: number; status: string };
  result(): EvaluationResult;
}

declare global {
  interface Window {
    __viewer?: ViewerHook;
  }
}

const hook = { state: 'loading', error: null, firstFrameMs: null } as ViewerHook;
window.__viewer = hook;

function showError(message: string): void {
  hook.state = 'error';
  hook.error = message;
  const el = byTestId('viewer-error');
  el.textContent = message;
  el.hidden = false;
  // nothing else on the page works without a creature
  document.querySelector<HTMLElement>('.layout')!.hidden = true;
  byTestId('share').hidden = true;
  document.title = 'Creature viewer — error';
}

function messageOf(e: unknown): string {
  if (e instanceof ViewerError) return e.message;
  if (e instanceof InvalidBodyError) return `this creature cannot be simulated: ${e.problems.map((p) => p.message).join('; ')}`;
  return `the viewer failed: ${e instanceof Error ? e.message : String(e)}`;
}

window.addEventListener('error', (e) => {
  // Chrome reports a benign ResizeObserver notice as an error event; it is not a failure
  if (/ResizeObserver loop/.test(e.message)) return;
  showError(messageOf(e.error ?? e.message));
});
window.addEventListener('unhandledrejection', (e) => showError(messageOf(e.reason)));
// The creature is read from the address once, at load; a new fragment (another self-contained link
// pasted into the same tab) changes only the fragment, so load the page again for it.
window.addEventListener('hashchange', () => location.reload());

function expectedScore(src: CreatureSource) {
  if (src.archived) return { fitness: src.archived.fitness, area: src.archived.area, damage: src.archived.damage };
  return src.linkScore === undefined ? null : { fitness: src.linkScore };
}

/**
 * The three.js scene, or where WebGL is missing (or fails) a flat 2D picture on a fresh canvas: the
 * replay, its check, the gait panel and the controls need no WebGL, so they work the same either way.
 */
function makeStage(replay: Replay): Stage {
  const canvas = byTestId<HTMLCanvasElement>('viewer-canvas');
  let why = 'this browser gives the page no WebGL';
  if (webglAvailable()) {
    try {
      return new CreatureScene(canvas, replay.sim.body);
    } catch (e) {
      why = `WebGL failed (${(e as Error).message})`;
    }
  }
  // a canvas that tried WebGL cannot give a 2D context: start from a fresh one
  const flat = document.createElement('canvas');
  flat.dataset.testid = 'viewer-canvas';
  flat.dataset.renderer = '2d';
  flat.setAttribute('aria-label', 'the creature, drawn flat');
  canvas.replaceWith(flat);
  const note = document.createElement('div');
  note.className = 'stage-note';
  note.dataset.testid = 'stage-note';
  note.textContent = `${why}: a flat picture instead, from one side; the replay and its check are the same`;
  flat.after(note);
  return new FlatScene(flat, replay.sim.body);
}

async function main(): Promise<void> {
  const src = await loadSource(parseRoute(location), document.baseURI);
  byTestId('creature-title').textContent = src.title;
  document.title = `${src.title} — creature viewer`;
  renderInfo(byTestId('creature-info'), src);

  let engine;
  try {
    engine = await loadBrowserEngine(src.evaluation.sim);
  } catch (e) {
    throw new ViewerError(`cannot load the simulation engine: ${(e as Error).message}`);
  }
  const replay = new Replay(engine, src.genome, src.evaluation);
  const scene = makeStage(replay);

  const hud = new Hud(byTestId('hud'));
  const gait = new GaitPanel(byTestId('gait-panel'), replay.sim.body.limbs.map((l) => l.type));
  const verification = new VerificationPanel(byTestId('verification'), expectedScore(src), src.archived ? 'archive' : 'link');
  let lastEnded = -1;
  let replayedScore: number | undefined;
  // The verdict comes from a second run stepped ahead of the picture; the playback's end is checked again.
  const check = expectedScore(src)
    ? new BackgroundCheck(
        engine,
        src.genome,
        src.evaluation,
        (p) => verification.checking(p.done, p.total, p.etaSeconds),
        (result) => {
          if (!verification.comparison) verification.ended(result);
          replayedScore ??= result.fitness;
        },
      )
    : null;
  wireShare(byTestId('share'), src, () => src.archived?.fitness ?? src.linkScore ?? replayedScore);

  let drawn = '';
  let damage: readonly number[] = [];
  const draw = () => {
    const sim = replay.sim;
    const o = controls.overlays;
    const mode = player.seeking ? 'seeking' : player.playing || replay.finished ? '' : 'paused';
    // what the frame shows; nothing to redo while it stays the same (paused)
    const key = `${replay.runs}/${replay.step}/${replay.finished}/${o.damage}${o.contacts}${o.axes}/${player.speed}/${mode}`;
    const changed = key !== drawn;
    drawn = key;
    const result = changed ? sim.result() : null;
    if (result) damage = result.damageByLimb;
    scene.draw({ state: sim.state, touching: sim.touching, damageByLimb: damage }, o, changed);
    if (hook.firstFrameMs === null) hook.firstFrameMs = performance.now();
    controls.update();
    if (!result) return;
    hud.update(replay, result, player.speed, mode);
    gait.draw(replay, result);
    // each simulation that reaches its end is checked once
    if (replay.finished && lastEnded !== replay.runs) {
      lastEnded = replay.runs;
      replayedScore = result.fitness;
      check?.cancel(); // the playback got there first
      verification.ended(result);
    }
  };
  const guarded = () => {
    try {
      draw();
    } catch (e) {
      player.stop();
      showError(messageOf(e));
    }
  };
  const player = new Player(replay, guarded);
  const controls = new Controls(byTestId('controls'), player);

  Object.defineProperties(hook, {
    frames: { get: () => scene.frames },
    renderer: { get: () => (scene instanceof FlatScene ? '2d' : 'webgl') },
    playing: { get: () => player.playing },
    speed: { get: () => player.speed },
    step: { get: () => replay.step },
    totalSteps: { get: () => replay.totalSteps },
    dt: { get: () => replay.dt },
    finished: { get: () => replay.finished },
    status: { get: () => verification.comparison?.verdict ?? 'replaying' },
    runs: { get: () => replay.runs },
  });
  Object.assign(hook, {
    play: () => player.play(),
    pause: () => player.pause(),
    setSpeed: (s: Speed) => player.setSpeed(s),
    seek: (step: number) => player.seek(step),
    restart: () => player.restart(),
    finish: () => {
      player.finish();
      const r = replay.result();
      return { fitness: r.fitness, area: r.area, damage: r.damage, status: hook.status };
    },
    result: () => replay.result(),
  } satisfies Partial<ViewerHook>);

  byTestId('stage-loading').hidden = true;
  guarded();
  hook.state = 'ready';
  player.play();
  player.start();
}

main().catch((e) => showError(messageOf(e)));
