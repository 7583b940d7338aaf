/** The scatter panel: generation k's creatures by score and by their contribution to the creature. */
import type { CreatureSummaryDto } from '../../shared/api.ts';
import { byTestId } from '../common/dom.ts';
import { getGeneration } from './api.ts';
import { percent } from './format.ts';
import { type PageContext, type Panel, bind, messageOf, setPanel } from './page.ts';
import type { Measure } from './route.ts';
import { type ScatterPoint, renderScatter } from './scatter.ts';

export function scatterPanel(p: PageContext): Panel {
  const { creature, g } = p;
  const generationCache = new Map<number, Promise<CreatureSummaryDto[]>>();
  const generationOf = (k: number) => {
    let q = generationCache.get(k);
    if (!q) {
      q = getGeneration(p.runId, k);
      q.catch(() => generationCache.delete(k));
      generationCache.set(k, q);
    }
    return q;
  };
  const showOthers = byTestId<HTMLInputElement>('show-others');
  const logX = byTestId<HTMLInputElement>('log-x');
  let data: { points: ScatterPoint[]; k: number; measure: Measure } | null = null;
  let seq = 0;

  const draw = () => {
    if (!data) return;
    renderScatter(byTestId('scatter'), data.points, {
      creatureId: creature.id,
      k: data.k,
      creatureGeneration: g,
      measure: data.measure,
      showOthers: showOthers.checked,
      logX: logX.checked,
      href: p.viewer,
      tooltip: p.tooltip,
    });
  };

  const load = async () => {
    const mine = ++seq;
    bind('k').textContent = String(p.kOf());
    if (g === 0) {
      data = null;
      byTestId('scatter-summary').textContent = '';
      setPanel('scatter', 'empty', `Creature #${creature.id} is in generation 0: it has no ancestors.`);
      return;
    }
    setPanel('scatter', 'loading');
    const k = p.kOf();
    const m = p.view.measure;
    try {
      const [c, members] = await Promise.all([p.contributions(k, m), generationOf(k)]);
      if (mine !== seq) return;
      const share = new Map(c.ancestors.map((a) => [a.id, a.contribution]));
      const points: ScatterPoint[] = members.map((x) => ({
        id: x.id,
        generation: x.generation,
        fitness: x.fitness,
        contribution: share.get(x.id) ?? 0,
        operator: x.operator,
        elite: x.elite,
      }));
      // an ancestor from an earlier generation standing in generation k's slots (a skipped generation)
      const here = new Set(members.map((x) => x.id));
      for (const a of c.ancestors) {
        if (!here.has(a.id)) points.push({ id: a.id, generation: null, fitness: a.fitness ?? NaN, contribution: a.contribution, operator: null, elite: false });
      }
      data = { points, k, measure: m };
      draw();
      const top = c.ancestors[0];
      const bestOfK = members.reduce<CreatureSummaryDto | null>((b, x) => (b === null || x.fitness > b.fitness ? x : b), null);
      // a gallery run holds only featured creatures and their ancestors: say so rather than imply a whole generation
      const kept = p.excerpt ? ' kept in this gallery excerpt' : '';
      const parts = [`${c.ancestors.length} of the ${members.length} creatures of generation ${k}${kept} ${c.ancestors.length === 1 ? 'is an ancestor' : 'are ancestors'} of #${creature.id}`];
      const sameAsTop = top && bestOfK && top.id === bestOfK.id;
      if (top) parts.push(`the largest, #${top.id}${sameAsTop ? ` (also the best of generation ${k})` : ''}, contributes ${percent(top.contribution)}`);
      if (bestOfK && !sameAsTop) parts.push(`the best of generation ${k}, #${bestOfK.id}, ${share.has(bestOfK.id) ? `contributes ${percent(share.get(bestOfK.id)!)}` : 'contributes nothing'}`);
      byTestId('scatter-summary').textContent = parts.join('; ') + '.';
      setPanel('scatter', 'ready');
    } catch (e) {
      if (mine !== seq) return;
      data = null;
      byTestId('scatter-summary').textContent = '';
      setPanel('scatter', 'error', `Could not load the ancestors in generation ${k}: ${messageOf(e)}`);
    }
  };

  showOthers.addEventListener('change', draw);
  logX.addEventListener('change', () => {
    showOthers.disabled = logX.checked;
    draw();
  });
  return { load, draw };
}
