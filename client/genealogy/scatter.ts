/**
 * The paper's Figures 1 and 3: the creatures of an ancestral generation k,
 * each at its contribution to the creature (x) and its own score (y).
 * Ancestors are filled dots (data-kind="ancestor"); the rest of generation k,
 * which left nothing to the creature, are rings at contribution 0
 * (data-kind="other"). Zoom with the wheel, pan by dragging, double-click
 * to reset; hover for details, click to open the creature in the viewer.
 */
import * as d3 from 'd3';
import { operatorLabel, percent, score, slots } from './format.ts';
import type { Tooltip } from './tooltip.ts';
import { chartSvg, chartWidth, plotArea, squarishHeight } from '../common/chart-frame.ts';

export interface ScatterPoint {
  id: number;
  /** Null for an ancestor from an earlier generation standing in generation k's slots. */
  generation: number | null;
  fitness: number;
  contribution: number;
  operator: string | null;
  elite: boolean;
}

export interface ScatterOptions {
  creatureId: number;
  /** The ancestral generation shown, and the creature's. */
  k: number;
  creatureGeneration: number;
  measure: 'pedigree' | 'genetic';
  /** Draw the rest of generation k at contribution 0. */
  showOthers: boolean;
  logX: boolean;
  href: (id: number) => string;
  tooltip: Tooltip;
}

const MARGIN = { top: 14, right: 18, bottom: 44, left: 58 };

export function renderScatter(host: HTMLElement, points: readonly ScatterPoint[], o: ScatterOptions): void {
  host.replaceChildren();
  const width = chartWidth(host, 320, 560);
  const height = squarishHeight(width);
  const iw = width - MARGIN.left - MARGIN.right;
  const ih = height - MARGIN.top - MARGIN.bottom;

  const ancestors = points.filter((p) => p.contribution > 0 && Number.isFinite(p.fitness));
  const others = o.showOthers && !o.logX ? points.filter((p) => p.contribution === 0 && Number.isFinite(p.fitness)) : [];
  const shown = [...others, ...ancestors];

  const svg = chartSvg(host, { className: 'chart scatter-svg', width, height, label: `score against contribution of the generation-${o.k} ancestors` });
  const clipId = `scatter-clip-${Math.random().toString(36).slice(2)}`;
  svg.append('defs').append('clipPath').attr('id', clipId).append('rect').attr('width', iw).attr('height', ih);
  const { g } = plotArea(svg, width, height, MARGIN);

  const maxC = d3.max(ancestors, (p) => p.contribution) ?? 1;
  const minC = d3.min(ancestors, (p) => p.contribution) ?? 1e-3;
  const x0: d3.ScaleContinuousNumeric<number, number> = o.logX
    ? d3.scaleLog().domain([minC / 1.6, Math.min(1, maxC * 1.6)]).range([0, iw])
    : d3.scaleLinear().domain([-maxC * 0.03, maxC * 1.06]).range([0, iw]); // a little left of 0, so the dots at 0 clear the axis
  const fit = d3.extent(shown, (p) => p.fitness) as [number, number] | [undefined, undefined];
  const lo = fit[0] ?? 0;
  const hi = fit[1] ?? 1;
  const pad = (hi - lo) * 0.08 || Math.abs(hi) * 0.1 || 1;
  const y0 = d3.scaleLinear().domain([lo - pad, hi + pad]).range([ih, 0]).nice();

  const gridY = g.append('g').attr('class', 'grid');
  const axisX = g.append('g').attr('class', 'axis').attr('transform', `translate(0,${ih})`);
  const axisY = g.append('g').attr('class', 'axis');
  g.append('text')
    .attr('class', 'axis-label')
    .attr('x', iw / 2)
    .attr('y', ih + 36)
    .attr('text-anchor', 'middle')
    .text(`contribution to #${o.creatureId} (${o.measure} measure${o.logX ? ', log scale' : ''})`);
  g.append('text')
    .attr('class', 'axis-label')
    .attr('transform', `translate(${-44},${ih / 2}) rotate(-90)`)
    .attr('text-anchor', 'middle')
    .text(`score of the generation-${o.k} creature`);

  // the zoom layer: a background that takes the gestures between the dots, and the dots, clipped to the plot
  const layer = g.append('g').attr('class', 'zoom-layer');
  layer.append('rect').attr('class', 'plot-bg').attr('width', iw).attr('height', ih);
  const dots = layer.append('g').attr('clip-path', `url(#${clipId})`).attr('class', 'dots');

  const links = dots
    .selectAll<SVGAElement, ScatterPoint>('a')
    .data(shown, (p) => p.id)
    .join('a')
    .attr('href', (p) => o.href(p.id))
    .attr('data-creature-id', (p) => p.id)
    .attr('data-kind', (p) => (p.contribution > 0 ? 'ancestor' : 'other'))
    .attr('aria-label', (p) => `creature ${p.id}: score ${score(p.fitness)}, contribution ${percent(p.contribution)}`);
  const circles = links
    .append('circle')
    .attr('class', (p) => (p.contribution > 0 ? 'dot ancestor' : 'dot other'))
    .attr('r', (p) => (p.contribution > 0 ? 5 : 3.5));

  const back = o.creatureGeneration - o.k;
  links
    .on('pointerenter', (event: PointerEvent, p) => {
      d3.select(event.currentTarget as SVGAElement).raise().classed('hover', true);
      const rows = [
        { label: 'score', value: score(p.fitness) },
        { label: 'contribution', value: p.contribution > 0 ? percent(p.contribution) : 'none (not an ancestor)' },
      ];
      const s = o.measure === 'pedigree' && p.contribution > 0 ? slots(p.contribution, back) : null;
      if (s) rows.push({ label: 'fills', value: s });
      if (p.operator) rows.push({ label: 'made by', value: operatorLabel(p.operator) + (p.elite ? ' (elite)' : '') });
      o.tooltip.show(event, `creature #${p.id} · ${p.generation === null ? `before generation ${o.k}` : `generation ${p.generation}`}`, rows, 'click to open in the viewer');
    })
    .on('pointermove', (event: PointerEvent) => o.tooltip.move(event))
    .on('pointerleave', (event: PointerEvent) => {
      d3.select(event.currentTarget as SVGAElement).classed('hover', false);
      o.tooltip.hide();
    });

  const draw = (x: d3.ScaleContinuousNumeric<number, number>, y: d3.ScaleLinear<number, number>) => {
    axisX.call(o.logX ? d3.axisBottom(x).ticks(6, '~%') : d3.axisBottom(x).ticks(Math.max(3, Math.floor(iw / 80))).tickFormat(d3.format('~%')));
    axisY.call(d3.axisLeft(y).ticks(Math.max(3, Math.floor(ih / 50))));
    gridY.call(
      d3
        .axisLeft(y)
        .ticks(Math.max(3, Math.floor(ih / 50)))
        .tickSize(-iw)
        .tickFormat(() => ''),
    );
    gridY.select('.domain').remove();
    circles.attr('cx', (p) => x(p.contribution > 0 ? p.contribution : 0)).attr('cy', (p) => y(p.fitness));
  };
  draw(x0, y0);

  const zoom = d3
    .zoom<SVGGElement, unknown>()
    .scaleExtent([1, 200])
    .extent([
      [0, 0],
      [iw, ih],
    ])
    .translateExtent([
      [-iw * 0.1, -ih * 0.1],
      [iw * 1.1, ih * 1.1],
    ])
    .on('zoom', (event: d3.D3ZoomEvent<SVGGElement, unknown>) => {
      draw(event.transform.rescaleX(x0), event.transform.rescaleY(y0));
    });
  layer.call(zoom).on('dblclick.zoom', null);
  layer.on('dblclick', () => layer.transition().duration(250).call(zoom.transform, d3.zoomIdentity));

  if (ancestors.length === 0) {
    g.append('text').attr('class', 'empty-note').attr('x', iw / 2).attr('y', ih / 2).attr('text-anchor', 'middle').text('no ancestors in this generation');
  }
}
