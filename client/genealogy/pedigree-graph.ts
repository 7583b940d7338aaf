/**
 * The pedigree graph around a creature: one column per generation (oldest
 * on the left, the creature on the right), an edge from each parent to its
 * child (dashed for a single parent: mutation copies, elites, clones), each
 * node sized by its contribution to the creature and coloured by its score.
 * Wheel to zoom, drag to pan; hover a node for its details and to light up
 * its lines of descent; click it to open that creature in the viewer.
 */
import * as d3 from 'd3';
import type { GraphEdgeDto, GraphNodeDto, PedigreeGraphDto } from '../../shared/genealogy-api.ts';
import { layoutPedigree } from './layout.ts';
import { operatorLabel, percent, score, slots } from './format.ts';
import type { Tooltip } from './tooltip.ts';
import { chartSvg, chartWidth } from '../common/chart-frame.ts';

export interface GraphOptions {
  /** Contribution of each node to the creature, at the node's own generation (the creature: 1). */
  contribution: ReadonlyMap<number, number>;
  measure: 'pedigree' | 'genetic';
  href: (id: number) => string;
  tooltip: Tooltip;
}

export interface GraphHandle {
  fit(): void;
  zoomBy(factor: number): void;
}

/** More nodes than this are not drawn (SVG would crawl); the page asks for a smaller depth. */
export const MAX_GRAPH_NODES = 4000;

const ROW = 28;
const PAD = { top: 40, bottom: 24, left: 52, right: 64 };

/** Operators that take two parents: when both are the same creature (it was drawn twice) the child has one edge, of share 1. */
const TWO_PARENT_OPERATORS = new Set(['crossover', 'picking', 'grafting']);

export const nodeRadius = (contribution: number) => 3 + 11 * Math.sqrt(Math.max(0, Math.min(1, contribution)));

export function scoreColour(domain: [number, number]): (v: number) => string {
  const [lo, hi] = domain;
  const s = d3.scaleSequential(d3.interpolateViridis).domain([lo, hi > lo ? hi : lo + 1]);
  return (v) => (Number.isFinite(v) ? s(v) : '#bbb');
}

export function renderPedigreeGraph(host: HTMLElement, graph: PedigreeGraphDto, o: GraphOptions): GraphHandle {
  host.replaceChildren();
  const { nodes, edges } = graph;
  const weight = (id: number) => o.contribution.get(id) ?? 0;
  const layout = layoutPedigree(nodes, edges, weight);
  const cols = layout.generations.length;
  const width = chartWidth(host, 360, 900);
  const colGap = cols > 1 ? Math.max(width < 900 ? 84 : 120, (width - PAD.left - PAD.right) / (cols - 1)) : 0;
  const contentW = PAD.left + PAD.right + (cols - 1) * colGap;
  const contentH = PAD.top + PAD.bottom + Math.max(1, layout.maxRows) * ROW;
  const height = Math.round(Math.max(240, Math.min(620, contentH + 16)));
  const midY = PAD.top + (Math.max(1, layout.maxRows) * ROW) / 2;

  const pos = new Map<number, { x: number; y: number }>();
  for (const p of layout.placed.values()) pos.set(p.id, { x: PAD.left + p.col * colGap, y: midY + p.y * ROW });
  const byId = new Map(nodes.map((n) => [n.id, n]));
  const parentsOf = d3.group(edges, (e) => e.child);
  const childrenOf = d3.group(edges, (e) => e.parent);
  const colour = scoreColour(d3.extent(nodes, (n) => n.fitness) as [number, number]);
  // A crossover (or picking, grafting) of a creature with itself: drawn as the two-parent line it is, not as a copy's
  const selfed = (child: number) => TWO_PARENT_OPERATORS.has(byId.get(child)?.operator ?? '') && (parentsOf.get(child)?.length ?? 0) === 1;

  const svg = chartSvg(host, { className: 'chart graph-svg', width, height, label: `pedigree graph of creature ${graph.creature}, ${nodes.length} creatures over ${cols} generations` });
  svg.append('rect').attr('class', 'plot-bg').attr('width', width).attr('height', height);
  const world = svg.append('g').attr('class', 'world');

  world
    .append('g')
    .attr('class', 'columns')
    .selectAll('text')
    .data(layout.generations)
    .join('text')
    .attr('class', 'col-label')
    .attr('x', (_, i) => PAD.left + i * colGap)
    .attr('y', 18)
    .attr('text-anchor', 'middle')
    .text((gen) => `generation ${gen}`);

  const edgePath = (e: GraphEdgeDto) => {
    const a = pos.get(e.parent)!;
    const b = pos.get(e.child)!;
    const mx = (a.x + b.x) / 2;
    return `M${a.x},${a.y}C${mx},${a.y} ${mx},${b.y} ${b.x},${b.y}`;
  };
  const edgeSel = world
    .append('g')
    .attr('class', 'edges')
    .selectAll<SVGPathElement, GraphEdgeDto>('path')
    .data(edges.filter((e) => pos.has(e.parent) && pos.has(e.child)))
    .join('path')
    .attr('class', (e) => `edge ${e.share === 1 && !selfed(e.child) ? 'single' : 'pair'}${selfed(e.child) ? ' selfed' : ''}`)
    .attr('d', edgePath);

  const showLabels = nodes.length <= 160;
  const nodeSel = world
    .append('g')
    .attr('class', 'nodes')
    .selectAll<SVGAElement, GraphNodeDto>('a')
    .data(nodes, (n) => n.id)
    .join('a')
    .attr('class', (n) => `node${n.id === graph.creature ? ' self' : ''}${n.elite ? ' elite' : ''}`)
    .attr('href', (n) => o.href(n.id))
    .attr('data-creature-id', (n) => n.id)
    .attr('data-generation', (n) => n.generation)
    .attr('data-contribution', (n) => weight(n.id))
    .attr('aria-label', (n) => `creature ${n.id}, generation ${n.generation}, score ${score(n.fitness)}, contribution ${percent(weight(n.id))}`)
    .attr('transform', (n) => `translate(${pos.get(n.id)!.x},${pos.get(n.id)!.y})`);
  nodeSel
    .append('circle')
    .attr('r', (n) => nodeRadius(weight(n.id)))
    .attr('fill', (n) => colour(n.fitness));
  // labels in a layer of their own, so a node's link is just its circle (and its centre is the circle's)
  const labelSel = world
    .append('g')
    .attr('class', 'labels')
    .selectAll<SVGTextElement, GraphNodeDto>('text')
    .data(nodes.filter((n) => showLabels || weight(n.id) >= 0.05 || n.id === graph.creature))
    .join('text')
    .attr('class', (n) => `node-label${n.id === graph.creature ? ' self' : ''}`)
    .attr('x', (n) => pos.get(n.id)!.x + nodeRadius(weight(n.id)) + 3)
    .attr('y', (n) => pos.get(n.id)!.y)
    .attr('dy', '0.32em')
    .text((n) => `#${n.id}`);

  // lines of descent of the hovered node: its ancestors and descendants in the graph
  const lineage = (id: number) => {
    const on = new Set<number>([id]);
    const walk = (start: number, next: (n: number) => number[]) => {
      const stack = [start];
      while (stack.length) for (const m of next(stack.pop()!)) if (!on.has(m)) on.add(m), stack.push(m);
    };
    walk(id, (n) => (parentsOf.get(n) ?? []).map((e) => e.parent));
    walk(id, (n) => (childrenOf.get(n) ?? []).map((e) => e.child));
    return on;
  };
  nodeSel
    .on('pointerenter', (event: PointerEvent, n) => {
      const on = lineage(n.id);
      nodeSel.classed('dim', (m) => !on.has(m.id));
      labelSel.classed('dim', (m) => !on.has(m.id));
      edgeSel.classed('dim', (e) => !(on.has(e.parent) && on.has(e.child))).classed('lit', (e) => on.has(e.parent) && on.has(e.child));
      const c = weight(n.id);
      const back = (byId.get(graph.creature)?.generation ?? n.generation) - n.generation;
      const parents = (parentsOf.get(n.id) ?? []).map((e) => `#${e.parent}`);
      const rows = [
        { label: 'score', value: score(n.fitness) },
        { label: 'made by', value: operatorLabel(n.operator) + (n.elite ? ' (elite)' : '') },
        { label: 'contribution', value: percent(c) + (o.measure === 'genetic' ? ' (genetic)' : '') },
      ];
      const s = o.measure === 'pedigree' && back > 0 ? slots(c, back) : null;
      if (s) rows.push({ label: 'fills', value: s });
      if (selfed(n.id)) rows.push({ label: 'parents', value: `${parents[0]} twice (with itself)` });
      else if (parents.length) rows.push({ label: parents.length > 1 ? 'parents' : 'parent', value: parents.join(', ') });
      o.tooltip.show(event, `creature #${n.id} · generation ${n.generation}`, rows, 'click to open in the viewer');
    })
    .on('pointermove', (event: PointerEvent) => o.tooltip.move(event))
    .on('pointerleave', () => {
      nodeSel.classed('dim', false);
      labelSel.classed('dim', false);
      edgeSel.classed('dim', false).classed('lit', false);
      o.tooltip.hide();
    });

  const zoom = d3
    .zoom<SVGSVGElement, unknown>()
    .scaleExtent([0.03, 4])
    .on('zoom', (event: d3.D3ZoomEvent<SVGSVGElement, unknown>) => world.attr('transform', event.transform.toString()));
  svg.call(zoom).on('dblclick.zoom', null);
  const fitTransform = () => {
    const k = Math.min(1, width / contentW, height / contentH);
    return d3.zoomIdentity.translate((width - contentW * k) / 2, (height - contentH * k) / 2).scale(k);
  };
  svg.call(zoom.transform, fitTransform());
  svg.on('dblclick', () => svg.transition().duration(250).call(zoom.transform, fitTransform()));
  return {
    fit: () => svg.transition().duration(250).call(zoom.transform, fitTransform()),
    zoomBy: (f) => svg.transition().duration(200).call(zoom.scaleBy, f),
  };
}
