/** The convergence and lineage panels: one request (the run's convergence), two charts. */
import type { ConvergenceDto } from '../../shared/genealogy-api.ts';
import { byTestId } from '../common/dom.ts';
import { getConvergence } from './api.ts';
import { convergenceLegend, renderConvergence } from './convergence-chart.ts';
import { effective, percent } from './format.ts';
import { OTHER, lineageLegend, renderLineage } from './lineage-chart.ts';
import { type PageContext, type Panel, bind, messageOf, setPanel } from './page.ts';

export function convergencePanel(p: PageContext): Panel {
  const { creature, g, run, runId } = p;
  let data: ConvergenceDto | null = null;
  let seq = 0;

  const draw = () => {
    if (!data) return;
    const d = data;
    const highlightGeneration = d.points.some((x) => x.id === creature.id) ? g : null;
    renderConvergence(byTestId('convergence-chart'), d, { highlightGeneration, href: p.viewer, tooltip: p.tooltip });
    const series = renderLineage(byTestId('lineage-chart'), d, { highlightGeneration, href: p.viewer, tooltip: p.tooltip });
    const named = series.filter((s) => s.key !== OTHER).length;
    bind('lineage-legend').replaceChildren(lineageLegend(series, p.viewer, Math.max(0, d.lineages.length - named)));
  };

  const load = async () => {
    const mine = ++seq;
    setPanel('convergence-chart', 'loading');
    setPanel('lineage-chart', 'loading');
    try {
      const d = await getConvergence(runId, p.view.measure);
      if (mine !== seq) return;
      data = d;
      bind('convergence-legend').replaceChildren(convergenceLegend());
      draw();
      const last = d.points.at(-1);
      const own = d.points.find((x) => x.id === creature.id);
      const founders = run?.params.population;
      const parts: string[] = [];
      if (last) parts.push(`the best of generation ${last.generation}, #${last.id}, descends from ${last.contributors}${founders ? ` of the ${founders}` : ''} generation-0 creatures, worth ${effective(last.effective)} equal founders`);
      if (own && own !== last) parts.push(`#${creature.id} (best of generation ${own.generation}) from ${own.contributors}, worth ${effective(own.effective)}`);
      if (d.identical.length) parts.push(`${d.identical.length} group${d.identical.length > 1 ? 's' : ''} of generations whose bests share the identical mix`);
      byTestId('convergence-summary').textContent = parts.length ? capitalise(parts.join('; ')) + '.' : '';
      const top = d.lineages[0];
      const share = (id: number) => (last?.mix.find((x) => x.id === id)?.share ?? 0);
      byTestId('lineage-summary').textContent =
        last && top !== undefined
          ? `${d.lineages.length} generation-0 lineage${d.lineages.length === 1 ? ' appears' : 's appear'} in the bests; founder #${top} has the largest share overall (${percent(share(top))} of the best of generation ${last.generation}).`
          : '';
      setPanel('convergence-chart', d.points.length ? 'ready' : 'empty');
      setPanel('lineage-chart', d.points.length ? 'ready' : 'empty');
    } catch (e) {
      if (mine !== seq) return;
      data = null;
      const message = `Could not load the convergence of run ${runId}: ${messageOf(e)}`;
      setPanel('convergence-chart', 'error', message);
      setPanel('lineage-chart', 'error', message);
    }
  };

  return { load, draw };
}

const capitalise = (s: string) => s.charAt(0).toUpperCase() + s.slice(1);
