/**
 * The score chart of a run, like the paper's Figures 4 and 6: per generation
 * the mean score with a band of ± one standard deviation, and the best score.
 * Plain SVG; the x axis spans the run's planned generations, so the lines
 * grow across it as the run advances.
 */
import type { GenerationStatsDto } from '../../shared/api.ts';
import { score } from './format.ts';
import { svg } from './dom.ts';

const W = 640;
const H = 300;
const M = { left: 56, right: 16, top: 30, bottom: 40 };

/** About `count` round tick values covering [lo, hi]. */
export function ticks(lo: number, hi: number, count = 5): number[] {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) ?? 10 * mag;
  const out: number[] = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Number(v.toPrecision(12)));
  return out;
}

export function renderChart(el: SVGSVGElement, stats: readonly GenerationStatsDto[], plannedGenerations: number): void {
  const done = stats.filter((s) => s.complete).sort((a, b) => a.generation - b.generation);
  el.replaceChildren();
  el.setAttribute('viewBox', `0 0 ${W} ${H}`);
  el.setAttribute('data-points', String(done.length));
  el.setAttribute('data-last-generation', String(done.at(-1)?.generation ?? -1));
  const xMax = Math.max(1, plannedGenerations, done.at(-1)?.generation ?? 0);
  let yLo = 0;
  let yHi = 0;
  for (const s of done) {
    yLo = Math.min(yLo, s.mean - s.sd, s.best);
    yHi = Math.max(yHi, s.mean + s.sd, s.best);
  }
  if (!(yHi > yLo)) yHi = yLo + 1;
  const pad = (yHi - yLo) * 0.05;
  yHi += pad;
  if (yLo < 0) yLo -= pad;
  const x = (g: number) => M.left + (g / xMax) * (W - M.left - M.right);
  const y = (v: number) => H - M.bottom - ((v - yLo) / (yHi - yLo)) * (H - M.top - M.bottom);

  // grid and axes
  const axis = svg('g', { class: 'axis' });
  for (const t of ticks(yLo, yHi)) {
    axis.append(svg('line', { x1: M.left, x2: W - M.right, y1: y(t), y2: y(t), class: 'grid' }));
    axis.append(svg('text', { x: M.left - 6, y: y(t) + 4, 'text-anchor': 'end' }, score(t)));
  }
  for (const t of ticks(0, xMax, Math.min(10, xMax)).filter((t) => Number.isInteger(t))) {
    axis.append(svg('line', { x1: x(t), x2: x(t), y1: H - M.bottom, y2: H - M.bottom + 4, class: 'tick' }));
    axis.append(svg('text', { x: x(t), y: H - M.bottom + 16, 'text-anchor': 'middle' }, t));
  }
  axis.append(svg('line', { x1: M.left, x2: W - M.right, y1: H - M.bottom, y2: H - M.bottom, class: 'frame' }));
  axis.append(svg('line', { x1: M.left, x2: M.left, y1: M.top, y2: H - M.bottom, class: 'frame' }));
  axis.append(svg('text', { x: (M.left + W - M.right) / 2, y: H - 6, 'text-anchor': 'middle', class: 'label' }, 'generation'));
  axis.append(svg('text', { x: 14, y: (M.top + H - M.bottom) / 2, 'text-anchor': 'middle', class: 'label', transform: `rotate(-90 14 ${(M.top + H - M.bottom) / 2})` }, 'score'));
  el.append(axis);

  if (done.length === 0) {
    el.append(svg('text', { x: (M.left + W - M.right) / 2, y: (M.top + H - M.bottom) / 2, 'text-anchor': 'middle', class: 'empty' }, 'no complete generation yet'));
    return;
  }
  const path = (pts: [number, number][]) => pts.map(([a, b], i) => `${i ? 'L' : 'M'}${a.toFixed(1)},${b.toFixed(1)}`).join(' ');
  const upper = done.map((s) => [x(s.generation), y(s.mean + s.sd)] as [number, number]);
  const lower = done.map((s) => [x(s.generation), y(s.mean - s.sd)] as [number, number]).reverse();
  el.append(svg('path', { d: `${path([...upper, ...lower])} Z`, class: 'band', 'data-testid': 'chart-band' }));
  el.append(svg('path', { d: path(done.map((s) => [x(s.generation), y(s.mean)])), class: 'mean', 'data-testid': 'chart-mean' }));
  el.append(svg('path', { d: path(done.map((s) => [x(s.generation), y(s.best)])), class: 'best', 'data-testid': 'chart-best' }));
  for (const [i, s] of done.entries()) {
    const before = done[i - 1];
    // Every creature, elites too, is scored afresh in each generation, under that generation's longer
    // evaluation and larger μ (damage weight): the best score can fall although the best creature lives on.
    const dropped = before !== undefined && before.generation === s.generation - 1 && s.best < before.best;
    const why = dropped
      ? ` (below generation ${before.generation}'s ${score(before.best)}: every generation scores its creatures afresh, elites too, under a longer evaluation and a larger damage weight μ)`
      : '';
    if (dropped) {
      el.append(
        svg(
          'text',
          { x: x(s.generation), y: y(s.best) + 14, 'text-anchor': 'middle', class: 'drop-note', 'data-testid': 'chart-drop', 'data-generation': s.generation },
          '↓ re-scored',
          svg('title', {}, `generation ${s.generation}: best ${score(s.best)}${why}`),
        ),
      );
    }
    el.append(
      svg('circle', { cx: x(s.generation), cy: y(s.best), r: 3, class: 'best-dot' }, svg('title', {}, `generation ${s.generation}: best ${score(s.best)}, mean ${score(s.mean)} ± ${score(s.sd)}${why}`)),
      svg('circle', { cx: x(s.generation), cy: y(s.mean), r: 2.5, class: 'mean-dot' }, svg('title', {}, `generation ${s.generation}: mean ${score(s.mean)} ± ${score(s.sd)}`)),
    );
  }
  // legend, above the plot on the right
  const lx = W - M.right - 190;
  const ly = 6;
  const legend = svg(
    'g',
    { class: 'legend' },
    svg('line', { x1: lx, x2: lx + 18, y1: ly + 8, y2: ly + 8, class: 'best' }),
    svg('text', { x: lx + 24, y: ly + 12 }, 'best'),
    svg('rect', { x: lx + 70, y: ly + 2, width: 18, height: 12, class: 'band' }),
    svg('line', { x1: lx + 70, x2: lx + 88, y1: ly + 8, y2: ly + 8, class: 'mean' }),
    svg('text', { x: lx + 94, y: ly + 12 }, 'mean ± sd'),
  );
  el.append(legend);
}
