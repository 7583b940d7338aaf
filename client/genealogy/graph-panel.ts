/** The pedigree graph panel: the creature's ancestors back `depth` generations, coloured by score. */
import * as d3 from 'd3';
import type { PedigreeGraphDto } from '../../shared/genealogy-api.ts';
import { byTestId } from '../common/dom.ts';
import { getPedigree } from './api.ts';
import { score } from './format.ts';
import { type PageContext, type Panel, bind, messageOf, setPanel } from './page.ts';
import { type GraphHandle, MAX_GRAPH_NODES, renderPedigreeGraph, scoreColour } from './pedigree-graph.ts';
import type { Measure } from './route.ts';

export function graphPanel(p: PageContext): Panel {
  const { creature, g } = p;
  let data: { graph: PedigreeGraphDto; contribution: Map<number, number>; measure: Measure } | null = null;
  let handle: GraphHandle | null = null;
  let seq = 0;

  const draw = () => {
    if (!data) return;
    handle = renderPedigreeGraph(byTestId('pedigree-graph'), data.graph, { contribution: data.contribution, measure: data.measure, href: p.viewer, tooltip: p.tooltip });
  };

  const load = async () => {
    const mine = ++seq;
    setPanel('pedigree-graph', 'loading');
    const depth = g === 0 ? 0 : p.depthOf();
    const m = p.view.measure;
    try {
      const graph = await getPedigree(creature.id, depth);
      if (mine !== seq) return;
      if (graph.nodes.length > MAX_GRAPH_NODES) {
        data = null;
        byTestId('pedigree-summary').textContent = '';
        setPanel('pedigree-graph', 'empty', `${graph.nodes.length.toLocaleString('en-US')} creatures are too many to draw: choose a smaller depth (at most ${MAX_GRAPH_NODES.toLocaleString('en-US')} creatures).`);
        return;
      }
      // each node's contribution to the creature, from its own generation's contributions
      const levels = [...new Set(graph.nodes.map((n) => n.generation))].filter((j) => j < g);
      const maps = await mapLimit(levels, 4, (j) => p.contributions(j, m));
      if (mine !== seq) return;
      const contribution = new Map<number, number>([[creature.id, 1]]);
      const levelOf = new Map(levels.map((j, i) => [j, new Map(maps[i].ancestors.map((a) => [a.id, a.contribution]))]));
      for (const n of graph.nodes) if (n.id !== creature.id) contribution.set(n.id, levelOf.get(n.generation)?.get(n.id) ?? 0);
      data = { graph, contribution, measure: m };
      draw();
      const gens = d3.extent(graph.nodes, (n) => n.generation) as [number, number];
      const fit = d3.extent(graph.nodes, (n) => n.fitness) as [number, number];
      byTestId('pedigree-summary').textContent =
        g === 0
          ? `#${creature.id} is a generation-0 creature: it has no parents.`
          : `${graph.nodes.length} creatures and ${graph.edges.length} parent links from generation ${gens[0]} to ${gens[1]}; an ancestor reached along several lines of descent is drawn once.`;
      const colour = scoreColour(fit);
      bind('score-gradient').style.background = `linear-gradient(90deg, ${d3.range(0, 1.0001, 0.125).map((t) => colour(fit[0] + t * (fit[1] - fit[0]))).join(', ')})`;
      bind('score-range').textContent = `(${score(fit[0])} to ${score(fit[1])})`;
      setPanel('pedigree-graph', 'ready');
    } catch (e) {
      if (mine !== seq) return;
      data = null;
      byTestId('pedigree-summary').textContent = '';
      setPanel('pedigree-graph', 'error', `Could not load the pedigree: ${messageOf(e)}`);
    }
  };

  byTestId('graph-fit').addEventListener('click', () => handle?.fit());
  byTestId('graph-zoom-in').addEventListener('click', () => handle?.zoomBy(1.5));
  byTestId('graph-zoom-out').addEventListener('click', () => handle?.zoomBy(1 / 1.5));
  return { load, draw };
}

/** f over the items, at most `limit` at a time, results in order. */
async function mapLimit<T, R>(items: readonly T[], limit: number, f: (t: T) => Promise<R>): Promise<R[]> {
  const out = new Array<R>(items.length);
  let next = 0;
  await Promise.all(
    Array.from({ length: Math.min(limit, items.length) }, async () => {
      while (next < items.length) {
        const i = next++;
        out[i] = await f(items[i]);
      }
    }),
  );
  return out;
}
