/**
 * What the creature is and how to share it: run, generation, operator,
 * parents (links to their own viewer pages), the archived scores, and the
 * "copy link" / "download genome" buttons.
 */
import { byTestId } from '../common/dom.ts';
import { encodeGenome } from '../../shared/genome.ts';
import type { LinkPayload } from '../../shared/links.ts';
import { scheduleFor } from '../../shared/params.ts';
import { archivedLink, creatureHref, selfContainedLink } from './routes.ts';
import type { CreatureSource } from './source.ts';

const esc = (s: string) => s.replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);

export function renderInfo(root: HTMLElement, src: CreatureSource): void {
  const a = src.archived;
  const rows: string[] = [];
  if (a && src.route.kind === 'archived') {
    const style = src.route.style;
    const parent = (id: number | null) =>
      id === null ? '—' : `<a data-testid="parent-link" href="${esc(creatureHref(a.runId, id, style))}">#${id}</a>`;
    const parents = a.parentA === null && a.parentB === null ? 'none' : a.parentA === a.parentB ? parent(a.parentA) : `${parent(a.parentA)} × ${parent(a.parentB)}`;
    rows.push(
      `<span>run <b>${a.runId}</b></span>`,
      `<span>generation <b>${a.generation}</b> · #${a.index}</span>`,
      `<span>operator <b data-testid="creature-operator">${esc(a.operator)}</b>${a.elite ? ' (elite)' : ''}</span>`,
      `<span data-testid="creature-parents">parents ${parents}</span>`,
      `<span>${a.limbs} limbs</span>`,
    );
  } else {
    rows.push(`<span>self-contained link · generation ${src.evaluation.generation}</span>`);
  }
  const e = src.evaluation;
  rows.push(`<span>${scheduleFor(e.fitness, e.generation).seconds} s at dt ${e.sim.dt} · ${e.sim.engine === 'ode' ? 'ODE 0.16.2' : esc(e.sim.rapierBuild)} · ${esc(e.fitness.variant)} fitness</span>`);
  root.innerHTML = rows.join('');
}

/** Wires the share buttons. `score` gives the best known score to carry in a self-contained link. */
export function wireShare(root: HTMLElement, src: CreatureSource, score: () => number | undefined): void {
  const out = byTestId<HTMLInputElement>('share-url', root);
  const note = byTestId<HTMLElement>('share-note', root);
  const archivedButton = byTestId<HTMLButtonElement>('copy-archived-link', root);
  const linkButton = byTestId<HTMLButtonElement>('copy-self-contained-link', root);
  const download = byTestId<HTMLButtonElement>('download-genome', root);

  const copy = async (url: string, what: string) => {
    out.value = url;
    out.hidden = false;
    try {
      await navigator.clipboard.writeText(url);
      note.textContent = `${what} copied`;
    } catch {
      // no clipboard (plain http, or permission refused): leave the link selected for a manual copy
      out.select();
      note.textContent = `${what}: copy it from the box`;
    }
  };

  const route = src.route;
  if (route.kind === 'archived' && src.archived) {
    const a = src.archived;
    archivedButton.hidden = false;
    archivedButton.addEventListener('click', () => void copy(archivedLink(document.baseURI, a.runId, a.id, route.style), 'archived link'));
  } else {
    archivedButton.hidden = true;
  }
  linkButton.addEventListener('click', () => {
    const payload: LinkPayload = { genome: src.genome, evaluation: src.evaluation, title: src.title.slice(0, 200) };
    const s = score();
    if (s !== undefined) payload.score = s;
    void copy(selfContainedLink(document.baseURI, payload), 'self-contained link');
  });
  download.addEventListener('click', () => {
    const name = src.archived ? `creature-${src.archived.runId}-${src.archived.id}.genome.json` : 'creature.genome.json';
    const url = URL.createObjectURL(new Blob([encodeGenome(src.genome) + '\n'], { type: 'application/json' }));
    const link = document.createElement('a');
    link.href = url;
    link.download = name;
    document.body.append(link);
    link.click();
    link.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10_000);
  });
}
