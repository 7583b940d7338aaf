/**
 * How the ancestry of the best creature of each generation is shared among
 * the generation-0 lineages: one stacked bar per generation, one colour per
 * founder (the founders with the largest total share over the run; the rest
 * together in grey). Hover for the shares, click a segment to open its
 * founder in the viewer.
 */
import * as d3 from 'd3';
import type { ConvergenceDto } from '../../shared/genealogy-api.ts';
import { percent } from './format.ts';
import type { Tooltip } from './tooltip.ts';
import { chartSvg, chartWidth, emptyNote, plotArea } from '../common/chart-frame.ts';

export interface LineageOptions {
  highlightGeneration: number | null;
  href: (id: number) => string;
  tooltip: Tooltip;
  /** Founders drawn in their own colour (default 10). */
  top?: number;
}

const MARGIN = { top: 12, right: 18, bottom: 40, left: 52 };
export const OTHER = 'other';
const PALETTE = [...d3.schemeTableau10];

export interface LineageSeries {
  /** A founder's id, or OTHER. */
  key: number | typeof OTHER;
  colour: string;
}

export function lineageSeries(data: ConvergenceDto, top = 10): LineageSeries[] {
  const named = data.lineages.slice(0, top).map((id, i) => ({ key: id, colour: PALETTE[i % PALETTE.length] }));
  return data.lineages.length > top ? [...named, { key: OTHER, colour: '#c3ccd6' }] : named;
}

type Row = { generation: number; id: number; others: number } & Record<string, number>;

export function renderLineage(host: HTMLElement, data: ConvergenceDto, o: LineageOptions): LineageSeries[] {
  host.replaceChildren();
  const series = lineageSeries(data, o.top ?? 10);
  const width = chartWidth(host, 360, 900);
  const height = 300;
  const svg = chartSvg(host, { className: 'chart lineage-svg', width, height, label: 'generation-0 mix of the best creature of each generation' });
  const { g, iw, ih } = plotArea(svg, width, height, MARGIN);
  if (data.points.length === 0) {
    emptyNote(g, iw, ih, 'no complete generation after generation 0 yet');
    return series;
  }

  const named = new Set(series.filter((s) => s.key !== OTHER).map((s) => s.key as number));
  const rows: Row[] = data.points.map((p) => {
    const row = { generation: p.generation, id: p.id, others: 0 } as Row;
    let rest = 0;
    for (const m of p.mix) {
      if (named.has(m.id)) row[String(m.id)] = m.share;
      else (rest += m.share), row.others++;
    }
    row[OTHER] = rest;
    return row;
  });
  const keys = series.map((s) => String(s.key));
  const stacked = d3
    .stack<Row>()
    .keys(keys)
    .value((r, k) => r[k] ?? 0)(rows);

  const x = d3
    .scaleBand<number>()
    .domain(rows.map((r) => r.generation))
    .range([0, iw])
    .paddingInner(rows.length > 60 ? 0.05 : 0.18)
    .paddingOuter(0.05);
  const y = d3.scaleLinear().domain([0, 1]).range([ih, 0]);
  g.append('g')
    .attr('class', 'grid')
    .call(
      d3
        .axisLeft(y)
        .ticks(4)
        .tickSize(-iw)
        .tickFormat(() => ''),
    )
    .select('.domain')
    .remove();
  const every = Math.max(1, Math.ceil(rows.length / Math.max(2, Math.floor(iw / 40))));
  g.append('g')
    .attr('class', 'axis')
    .attr('transform', `translate(0,${ih})`)
    .call(d3.axisBottom(x).tickValues(rows.map((r) => r.generation).filter((_, i) => i % every === 0)));
  g.append('g').attr('class', 'axis').call(d3.axisLeft(y).ticks(4, '~%'));
  g.append('text').attr('class', 'axis-label').attr('x', iw / 2).attr('y', ih + 34).attr('text-anchor', 'middle').text('generation (its best creature)');
  g.append('text')
    .attr('class', 'axis-label')
    .attr('transform', `translate(${-40},${ih / 2}) rotate(-90)`)
    .attr('text-anchor', 'middle')
    .text('share of the ancestry');

  const colour = new Map(series.map((s) => [String(s.key), s.colour]));
  const layers = g
    .append('g')
    .attr('class', 'layers')
    .selectAll('g')
    .data(stacked)
    .join('g')
    .attr('data-lineage', (s) => s.key)
    .attr('fill', (s) => colour.get(s.key)!);
  const segments = layers
    .selectAll<SVGAElement, d3.SeriesPoint<Row>>('a')
    .data((s) => s.filter((d) => d[1] - d[0] > 0).map((d) => Object.assign(d, { key: s.key })))
    .join('a')
    .attr('data-generation', (d) => d.data.generation)
    .attr('data-lineage', (d) => d.key);
  segments.filter((d) => d.key !== OTHER).attr('href', (d) => o.href(Number(d.key)));
  segments
    .append('rect')
    .attr('class', 'segment')
    .attr('x', (d) => x(d.data.generation)!)
    .attr('width', x.bandwidth())
    .attr('y', (d) => y(d[1]))
    .attr('height', (d) => Math.max(0, y(d[0]) - y(d[1])));
  segments
    .on('pointerenter', (event: PointerEvent, d) => {
      const share = d[1] - d[0];
      const rows2 =
        d.key === OTHER
          ? [
              { label: 'founders', value: `${d.data.others} others` },
              { label: 'together', value: percent(share) },
            ]
          : [{ label: 'share', value: percent(share) }];
      const title = d.key === OTHER ? `generation ${d.data.generation}: the smaller founders` : `generation ${d.data.generation}: founder #${d.key}`;
      o.tooltip.show(event, title, [{ label: 'best creature', value: `#${d.data.id}` }, ...rows2], d.key === OTHER ? undefined : 'click to open the founder in the viewer');
    })
    .on('pointermove', (event: PointerEvent) => o.tooltip.move(event))
    .on('pointerleave', () => o.tooltip.hide());

  if (o.highlightGeneration !== null && x(o.highlightGeneration) !== undefined) {
    g.append('rect')
      .attr('class', 'highlight-bar')
      .attr('x', x(o.highlightGeneration)! - 2)
      .attr('width', x.bandwidth() + 4)
      .attr('y', -3)
      .attr('height', ih + 6);
  }
  return series;
}

export function lineageLegend(series: readonly LineageSeries[], href: (id: number) => string, othersCount: number): HTMLElement {
  const ul = document.createElement('ul');
  ul.className = 'legend';
  for (const s of series) {
    const li = document.createElement('li');
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = s.colour;
    li.appendChild(sw);
    if (s.key === OTHER) li.append(`${othersCount} other founders`);
    else {
      const a = document.createElement('a');
      a.href = href(s.key);
      a.textContent = `#${s.key}`;
      li.appendChild(a);
    }
    ul.appendChild(li);
  }
  return ul;
}
