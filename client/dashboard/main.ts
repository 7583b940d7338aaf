/**
 * The dashboard (index.html): the runs, a form to start one, and the run
 * chosen (?run=ID) with its live progress, chart and best creatures. Runs
 * belong to the server: closing this page changes nothing.
 */
import type { RunDto } from '../../shared/api.ts';
import { listRuns } from './api.ts';
import { byTestId } from '../common/dom.ts';
import { fill, h } from './dom.ts';
import { newRunForm } from './new-run.ts';
import { type RunView, runView } from './run-view.ts';
import { renderRunsList } from './runs-list.ts';
import './dashboard.css';

const runsEl = byTestId('runs');
const formEl = byTestId('new-run');
const mainEl = byTestId('run-panel');
const bannerEl = byTestId('banner');

let runs: RunDto[] = [];
let current: { id: number; view: RunView } | null = null;

const selectedFromUrl = (): number | null => {
  const v = new URLSearchParams(location.search).get('run');
  return v !== null && /^\d{1,15}$/.test(v) ? Number(v) : null;
};
/** A ?run= that names no run at all (?run=abc): said so, rather than quietly showing another run. */
const badRunParam = (): string | null => {
  const v = new URLSearchParams(location.search).get('run');
  return v !== null && !/^\d{1,15}$/.test(v) ? v : null;
};
const showBadRunParam = (v: string) =>
  fill(mainEl, h('p', { class: 'note', 'data-testid': 'run-param-error' }, `“?run=${v.slice(0, 40)}” is not a run: runs are numbered (e.g. ?run=3). Choose one from the list.`));

function showBanner(message: string | null): void {
  bannerEl.hidden = message === null;
  bannerEl.textContent = message ?? '';
}

async function refreshRuns(): Promise<void> {
  try {
    runs = await listRuns();
    showBanner(null);
  } catch (e) {
    showBanner(`Cannot list the runs: ${(e as Error).message}`);
    return;
  }
  renderRunsList(runsEl, runs, current?.id ?? null, (id) => open(id, true));
  if (!current && runs.length > 0 && selectedFromUrl() === null && badRunParam() === null) open(runs[0].id, false);
}

function open(id: number, push: boolean): void {
  if (current?.id === id) return;
  current?.view.dispose();
  const view = runView(id, {
    onChange: (r) => {
      const i = runs.findIndex((x) => x.id === r.id);
      if (i >= 0 && runs[i].status !== r.status) {
        runs[i] = r;
        renderRunsList(runsEl, runs, current?.id ?? null, (x) => open(x, true));
      }
    },
  });
  current = { id, view };
  fill(mainEl, view.el);
  if (push) history.pushState({ run: id }, '', `?run=${id}`);
  else if (selectedFromUrl() !== id) history.replaceState({ run: id }, '', `?run=${id}`);
  document.title = `Run #${id} — upright`;
  renderRunsList(runsEl, runs, id, (x) => open(x, true));
}

window.addEventListener('popstate', () => {
  const id = selectedFromUrl();
  if (id !== null) open(id, false);
  else if (badRunParam() !== null) {
    current?.view.dispose();
    current = null;
    showBadRunParam(badRunParam()!);
  }
});

fill(
  formEl,
  newRunForm((run) => {
    runs = [run, ...runs.filter((r) => r.id !== run.id)];
    open(run.id, true);
  }),
);
const initial = selectedFromUrl();
if (initial !== null) open(initial, false);
else if (badRunParam() !== null) showBadRunParam(badRunParam()!);
else fill(mainEl, h('p', { class: 'muted' }, 'Choose a run, or start one.'));
void refreshRuns();
setInterval(() => void refreshRuns(), 5000);
