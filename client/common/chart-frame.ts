/**
 * The frame every d3 chart of the pages draws in: an <svg> as wide as its
 * panel, in user units equal to pixels at that width (so text keeps its size,
 * and a chart is redrawn, not scaled, when the panel resizes), labelled for
 * screen readers, with a plot area inside its margins.
 */
import * as d3 from 'd3';

export interface Margin {
  top: number;
  right: number;
  bottom: number;
  left: number;
}

export type Svg = d3.Selection<SVGSVGElement, unknown, null, undefined>;
export type Plot = d3.Selection<SVGGElement, unknown, null, undefined>;

/** The host's width, at least `min`; `fallback` while it is not laid out (hidden, or not in the page yet). */
export const chartWidth = (host: HTMLElement, min: number, fallback: number) => Math.max(min, host.clientWidth || fallback);

/** A height for a chart of this width that is neither a strip nor a tower: 0.62 of it, within 300–440 px. */
export const squarishHeight = (width: number) => Math.round(Math.min(440, Math.max(300, width * 0.62)));

/** Appends the chart's svg to host (emptied first, before its width is read). `className` is for the page's styles, `label` says what the chart shows. */
export function chartSvg(host: HTMLElement, o: { className: string; width: number; height: number; label: string }): Svg {
  return d3
    .select(host)
    .append('svg')
    .attr('class', o.className)
    .attr('viewBox', `0 0 ${o.width} ${o.height}`)
    .attr('width', o.width)
    .attr('height', o.height)
    .attr('role', 'img')
    .attr('aria-label', o.label);
}

/** The plot area inside the margins, with its size. */
export function plotArea(svg: Svg, width: number, height: number, m: Margin): { g: Plot; iw: number; ih: number } {
  return { g: svg.append('g').attr('transform', `translate(${m.left},${m.top})`), iw: width - m.left - m.right, ih: height - m.top - m.bottom };
}

/** A sentence in the middle of an empty plot (nothing to draw yet, rather than a blank chart). */
export function emptyNote(g: Plot, iw: number, ih: number, text: string): void {
  g.append('text').attr('class', 'empty-note').attr('x', iw / 2).attr('y', ih / 2).attr('text-anchor', 'middle').text(text);
}
