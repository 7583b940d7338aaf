/**
 * The "picture" column of the best-creature tables (a gallery run's too): a
 * small drawing of each creature, rendered here in the browser from its
 * replay (../common/film.ts): its end pose over a faint start pose, with the
 * head's path, so what evolved shows at a glance; hovering plays its frames.
 *
 * A picture needs the creature's genome and a replay, so a cell asks only
 * when it scrolls into view, one replay runs at a time (in slices that keep
 * the page responsive), and the films are kept for the page's life: a table
 * re-rendered after the next generation draws its known pictures at once.
 */
import { creatureSchema } from '../../shared/api.ts';
import type { Genome } from '../../shared/genome.ts';
import type { EvaluationParams } from '../../shared/params.ts';
import { apiRequest } from '../common/api.ts';
import { loadBrowserEngine } from '../common/engine.ts';
import { type Film, type Framing, drawFilmFrame, filmCreature, frameFilm } from '../common/film.ts';
import { h } from './dom.ts';

export const PICTURE_W = 96;
export const PICTURE_H = 64;
/** Frames a second when a picture plays on hover. */
const FPS = 8;

const films = new Map<number, Promise<{ film: Film; framing: Framing }>>();
const waiting: { id: number; run: () => void }[] = [];
let busy = false;
let observer: IntersectionObserver | null = null;

/** Films one creature after another: the replays share the page's one thread. */
function film(id: number): Promise<{ film: Film; framing: Framing }> {
  let p = films.get(id);
  if (!p) {
    p = new Promise((resolve, reject) => {
      waiting.push({
        id,
        run: () => {
          make(id).then(resolve, reject).finally(() => {
            busy = false;
            next();
          });
        },
      });
      next();
    });
    films.set(id, p);
    p.catch(() => films.delete(id)); // asked again by the next render
  }
  return p;
}

function next(): void {
  if (busy) return;
  const job = waiting.shift();
  if (!job) return;
  busy = true;
  job.run();
}

async function make(id: number): Promise<{ film: Film; framing: Framing }> {
  const c = await apiRequest(creatureSchema, `creatures/${id}`);
  const evaluation = c.evaluation as EvaluationParams;
  const engine = await loadBrowserEngine(evaluation.sim);
  const f = await filmCreature(engine, c.genome as Genome, evaluation);
  return { film: f, framing: frameFilm(f, PICTURE_W, PICTURE_H) };
}

function paint(canvas: HTMLCanvasElement, f: Film, framing: Framing, k?: number): void {
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  canvas.width = Math.round(PICTURE_W * dpr);
  canvas.height = Math.round(PICTURE_H * dpr);
  const ctx = canvas.getContext('2d');
  if (!ctx) return;
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  drawFilmFrame(ctx, PICTURE_W, PICTURE_H, f, framing, k, k === undefined);
}

function show(canvas: HTMLCanvasElement, id: number): void {
  canvas.dataset.state = 'loading';
  film(id).then(
    ({ film: f, framing }) => {
      paint(canvas, f, framing);
      canvas.dataset.state = 'drawn';
      canvas.dataset.frames = String(f.poses.length);
      canvas.title = `creature #${id}: its last pose over its first (faint), the head's path in magenta, ${f.seconds.toFixed(1)} s; hover to play`;
      let timer: ReturnType<typeof setInterval> | undefined;
      canvas.onpointerenter = () => {
        let k = 0;
        clearInterval(timer);
        timer = setInterval(() => {
          paint(canvas, f, framing, k);
          canvas.dataset.frame = String(k);
          k = (k + 1) % f.poses.length;
        }, 1000 / FPS);
      };
      canvas.onpointerleave = () => {
        clearInterval(timer);
        delete canvas.dataset.frame;
        paint(canvas, f, framing);
      };
    },
    (e: unknown) => {
      canvas.dataset.state = 'error';
      canvas.title = `no picture: ${e instanceof Error ? e.message : String(e)}`;
    },
  );
}

/** A table cell with the creature's picture, drawn once the cell comes into view. */
export function pictureCell(creatureId: number): HTMLElement {
  const canvas = h('canvas', {
    class: 'creature-picture',
    'data-testid': 'creature-picture',
    'data-creature': creatureId,
    'data-state': 'waiting',
    width: PICTURE_W,
    height: PICTURE_H,
    style: `width: ${PICTURE_W}px; height: ${PICTURE_H}px`,
    'aria-label': `a picture of creature ${creatureId}`,
  }) as HTMLCanvasElement;
  const td = h('td', { class: 'picture' }, canvas);
  if (typeof IntersectionObserver === 'undefined') {
    show(canvas, creatureId);
    return td;
  }
  observer ??= new IntersectionObserver(
    (entries) => {
      for (const e of entries) {
        if (!e.isIntersecting) continue;
        observer!.unobserve(e.target);
        show(e.target as HTMLCanvasElement, Number((e.target as HTMLElement).dataset.creature));
      }
    },
    { rootMargin: '200px' },
  );
  observer.observe(canvas);
  return td;
}
