/**
 * What every part of the genealogy page shares: the test hook, the page-wide
 * error, each chart panel's state, and what the panels know of the creature
 * on the page (PageContext).
 */
import type { CreatureSummaryDto, RunDto } from '../../shared/api.ts';
import type { ContributionsDto } from '../../shared/genealogy-api.ts';
import { byTestId } from '../common/dom.ts';
import { ApiError } from './api.ts';
import type { Measure, View } from './route.ts';
import type { Tooltip } from './tooltip.ts';

export type PanelName = 'scatter' | 'pedigree-graph' | 'convergence-chart' | 'lineage-chart';
export type PanelState = 'loading' | 'ready' | 'error' | 'empty';

export interface GenealogyHook {
  state: 'loading' | 'ready' | 'error';
  error: string | null;
  creatureId: number | null;
  runId: number | null;
  panels: Record<PanelName, PanelState>;
}

declare global {
  interface Window {
    __genealogy: GenealogyHook;
  }
}

export const hook: GenealogyHook = {
  state: 'loading',
  error: null,
  creatureId: null,
  runId: null,
  panels: { scatter: 'loading', 'pedigree-graph': 'loading', 'convergence-chart': 'loading', 'lineage-chart': 'loading' },
};
window.__genealogy = hook;

/** An element the page marks with data-bind (the legends' parts, the k shown in a heading). */
export const bind = (name: string) => {
  const el = document.querySelector<HTMLElement>(`[data-bind="${name}"]`);
  if (!el) throw new Error(`genealogy.html lacks [data-bind="${name}"]`);
  return el;
};

const errorBox = byTestId('genealogy-error');
export const loading = byTestId('genealogy-loading');

/** The whole page failed: one message, no charts. */
export function fail(message: string): void {
  hook.state = 'error';
  hook.error = message;
  errorBox.textContent = message;
  errorBox.hidden = false;
  loading.hidden = true;
  byTestId('charts').hidden = true;
  byTestId('controls').hidden = true;
  document.body.dataset.state = 'error';
}

export const messageOf = (e: unknown) => (e instanceof ApiError || e instanceof Error ? e.message : String(e));

/** One chart's state, with its message when it has none to draw; the page is ready once no chart is loading. */
export function setPanel(name: PanelName, state: PanelState, message?: string): void {
  hook.panels[name] = state;
  const host = byTestId(name);
  host.dataset.state = state;
  if (state === 'loading' && !host.querySelector('svg')) {
    host.replaceChildren(Object.assign(document.createElement('div'), { className: 'panel-loading', textContent: 'loading…' }));
  }
  if (state === 'error' || (state === 'empty' && message)) {
    const div = document.createElement('div');
    div.className = state === 'error' ? 'panel-error' : 'panel-empty';
    div.dataset.testid = state === 'error' ? 'panel-error' : 'panel-empty';
    div.setAttribute('role', state === 'error' ? 'alert' : 'status');
    div.textContent = message ?? '';
    host.replaceChildren(div);
  }
  const states = Object.values(hook.panels);
  if (hook.state !== 'error' && states.every((s) => s !== 'loading')) {
    hook.state = 'ready';
    document.body.dataset.state = 'ready';
  }
}

/** What the panels know of the creature on the page; `view` changes with the controls. */
export interface PageContext {
  readonly creature: CreatureSummaryDto;
  /** Its generation. */
  readonly g: number;
  readonly runId: number;
  /** Its run, null when it could not be read. */
  readonly run: RunDto | null;
  /** The run is a gallery excerpt: it holds only featured creatures and their ancestors. */
  readonly excerpt: boolean;
  readonly view: View;
  /** The ancestral generation and the graph depth in effect (the view's, or the defaults). */
  kOf(): number;
  depthOf(): number;
  /** The viewer's URL for a creature of the run. */
  viewer(id: number): string;
  /** Contributions of generation k to the creature, each asked of the server once (the scatter and the graph share them). */
  contributions(k: number, m: Measure): Promise<ContributionsDto>;
  readonly tooltip: Tooltip;
}

export interface Panel {
  /** Fetches what it shows (again, after a control changed) and draws it. */
  load(): Promise<void>;
  /** Draws what it has again, e.g. at a new width. */
  draw(): void;
}
