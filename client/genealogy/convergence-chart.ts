/**
 * Convergence of a run (GET /api/runs/:id/convergence): for the best
 * creature of each generation, how many generation-0 creatures contribute
 * to it, and how many equal founders its mix is worth (the inverse Simpson
 * index 1/Σw²). A ring marks a generation whose best has exactly the mix of
 * an earlier generation's best.
 */
import * as d3 from 'd3';
import type { ConvergenceDto, ConvergencePointDto } from '../../shared/genealogy-api.ts';
import { effective } from './format.ts';
import type { Tooltip } from './tooltip.ts';
import { chartSvg, chartWidth, emptyNote, plotArea, squarishHeight } from '../common/chart-frame.ts';

export interface ConvergenceOptions {
  /** Generation of the creature on the page, marked on the chart. */
  highlightGeneration: number | null;
  href: (id: number) => string;
  tooltip: Tooltip;
}

const MARGIN = { top: 14, right: 18, bottom: 44, left: 52 };
const SERIES = [
  { key: 'contributors', label: 'contributors (generation-0 creatures with a share)', cls: 'contributors' },
  { key: 'effective', label: 'effective ancestors (1/Σw²)', cls: 'effective' },
] as const;

export function renderConvergence(host: HTMLElement, data: ConvergenceDto, o: ConvergenceOptions): void {
  host.replaceChildren();
  const points = data.points;
  const width = chartWidth(host, 320, 560);
  const height = squarishHeight(width);
  const svg = chartSvg(host, { className: 'chart convergence-svg', width, height, label: 'contributors and effective ancestors of the best creature of each generation' });
  const { g, iw, ih } = plotArea(svg, width, height, MARGIN);
  if (points.length === 0) {
    emptyNote(g, iw, ih, 'no complete generation after generation 0 yet');
    return;
  }
  const gens = points.map((p) => p.generation);
  const [g0, g1] = [d3.min(gens)!, d3.max(gens)!];
  // half a generation of margin each side, so the first and last generations are not on the frame
  const x = d3
    .scaleLinear()
    .domain([g0 - 0.5, g1 + 0.5])
    .range([0, iw]);
  const step = iw / (g1 - g0 + 1);
  const top = Math.max(1, d3.max(points, (p) => p.contributors)!);
  const y = d3
    .scaleLinear()
    .domain([0, top * 1.12])
    .range([ih, 0])
    .nice();
  // whole numbers of founders while they are few
  const yTicks = y.ticks(5).filter((t) => top >= 5 || Number.isInteger(t));

  g.append('g')
    .attr('class', 'grid')
    .call(
      d3
        .axisLeft(y)
        .tickValues(yTicks)
        .tickSize(-iw)
        .tickFormat(() => ''),
    )
    .select('.domain')
    .remove();
  const every = Math.max(1, Math.ceil((g1 - g0 + 1) / Math.max(2, Math.floor(iw / 48))));
  g.append('g')
    .attr('class', 'axis')
    .attr('transform', `translate(0,${ih})`)
    .call(
      d3
        .axisBottom(x)
        .tickValues(d3.range(g0, g1 + 1).filter((v) => (v - g0) % every === 0))
        .tickFormat(d3.format('d')),
    );
  g.append('g').attr('class', 'axis').call(d3.axisLeft(y).tickValues(yTicks).tickFormat(d3.format('~g')));
  g.append('text').attr('class', 'axis-label').attr('x', iw / 2).attr('y', ih + 36).attr('text-anchor', 'middle').text('generation (its best creature)');
  g.append('text')
    .attr('class', 'axis-label')
    .attr('transform', `translate(${-38},${ih / 2}) rotate(-90)`)
    .attr('text-anchor', 'middle')
    .text('generation-0 ancestors');

  if (o.highlightGeneration !== null && o.highlightGeneration >= g0 && o.highlightGeneration <= g1) {
    g.append('rect').attr('class', 'highlight-band').attr('x', x(o.highlightGeneration) - step / 2).attr('width', step).attr('y', 0).attr('height', ih);
  }

  for (const s of SERIES) {
    const line = d3
      .line<ConvergencePointDto>()
      .x((p) => x(p.generation))
      .y((p) => y(p[s.key]));
    g.append('path').datum(points).attr('class', `series ${s.cls}`).attr('d', line);
    g.append('g')
      .selectAll('circle')
      .data(points)
      .join('circle')
      .attr('class', (p) => `marker ${s.cls}${p.sameMixAs !== null ? ' same-mix' : ''}`)
      .attr('data-generation', (p) => p.generation)
      .attr('cx', (p) => x(p.generation))
      .attr('cy', (p) => y(p[s.key]))
      .attr('r', points.length > 60 ? 2 : 3.5);
  }
  // identical mixes: a ring around the contributors marker
  g.append('g')
    .selectAll('circle')
    .data(points.filter((p) => p.sameMixAs !== null))
    .join('circle')
    .attr('class', 'same-mix-ring')
    .attr('cx', (p) => x(p.generation))
    .attr('cy', (p) => y(p.contributors))
    .attr('r', 7);

  // hover: the nearest generation
  const guide = g.append('line').attr('class', 'guide').attr('y1', 0).attr('y2', ih).attr('visibility', 'hidden');
  g.append('g')
    .attr('class', 'hover-bands')
    .selectAll('a')
    .data(points)
    .join('a')
    .attr('href', (p) => o.href(p.id))
    .attr('data-creature-id', (p) => p.id)
    .attr('data-generation', (p) => p.generation)
    .append('rect')
    .attr('class', 'hover-band')
    .attr('x', (p) => x(p.generation) - step / 2)
    .attr('width', step)
    .attr('y', 0)
    .attr('height', ih)
    .on('pointerenter', (event: PointerEvent, p) => {
      guide.attr('x1', x(p.generation)).attr('x2', x(p.generation)).attr('visibility', 'visible');
      const rows = [
        { label: 'best creature', value: `#${p.id}` },
        { label: 'contributors', value: String(p.contributors) },
        { label: 'effective', value: effective(p.effective) },
      ];
      if (p.sameMixAs !== null) rows.push({ label: 'same mix as', value: `the best of generation ${p.sameMixAs}` });
      const top = p.mix[0];
      if (top) rows.push({ label: 'largest founder', value: `#${top.id} (${(top.share * 100).toFixed(1)}%)` });
      o.tooltip.show(event, `generation ${p.generation}`, rows, 'click to open its best in the viewer');
    })
    .on('pointermove', (event: PointerEvent) => o.tooltip.move(event))
    .on('pointerleave', () => {
      guide.attr('visibility', 'hidden');
      o.tooltip.hide();
    });
}

/** The HTML legend of the convergence chart. */
export function convergenceLegend(): HTMLElement {
  const ul = document.createElement('ul');
  ul.className = 'legend';
  for (const s of SERIES) {
    const li = document.createElement('li');
    li.innerHTML = `<span class="swatch line ${s.cls}"></span>`;
    li.append(s.label);
    ul.appendChild(li);
  }
  const li = document.createElement('li');
  li.innerHTML = '<span class="swatch ring"></span>';
  li.append('same generation-0 mix as an earlier best');
  ul.appendChild(li);
  return ul;
}
