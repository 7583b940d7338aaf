/**
 * One run: its status and controls (pause, resume, stop, and breeding a halted
 * run on to a later generation), live progress from
 * its Server-Sent Events (run-events.ts), the score chart, and its best
 * creatures. A gallery run (an excerpt shipped with the app, shared/gallery.ts) shows its
 * title and description instead of a note.
 */
import type { GenerationStatsDto, RunDto } from '../../shared/api.ts';
import { EXCERPT_SENTENCE, galleryNoteOf } from '../../shared/gallery.ts';
import { ApiError, extendRun, generations, getRun, runAction, topCreatures } from './api.ts';
import { renderBestByGeneration, renderTop } from './best.ts';
import { renderChart } from './chart.ts';
import { fill, h, svg } from './dom.ts';
import { when } from './format.ts';
import { progressView } from './progress.ts';
import { type RunEvents, runEvents } from './run-events.ts';

const TERMINAL = new Set(['finished', 'stopped', 'failed']);
/** Statuses a run can be bred on from (POST /api/runs/:id/extend): any but running. */
const EXTENDABLE = new Set(['finished', 'stopped', 'paused', 'failed']);
/** The generation the extend control proposes: this many after the run's last. */
const EXTEND_BY = 10;

export interface RunView {
  readonly el: HTMLElement;
  dispose(): void;
}

export function runView(id: number, hooks: { onChange(run: RunDto): void }): RunView {
  const el = h('section', { class: 'run-view', 'data-testid': 'run-view', 'data-run-id': id }, h('p', { class: 'muted' }, `loading run ${id}…`));
  let disposed = false;
  let stream: RunEvents | null = null;
  let reloadTimer: ReturnType<typeof setTimeout> | undefined;
  /** Counts builds of the view: the callbacks of one that was rebuilt (its run's parameters changed) do nothing. */
  let builds = 0;

  const error = h('p', { class: 'form-error', 'data-testid': 'run-error', role: 'alert', hidden: true });
  const showError = (e: unknown) => {
    error.textContent = e instanceof Error ? e.message : String(e);
    error.hidden = false;
  };

  // The parts built from the run's parameters (the progress bars, the chart's axis, the facts) are built
  // again when they change, as breeding the run on raises its generation count.
  const build = async () => {
    const me = ++builds;
    const gone = () => disposed || me !== builds;
    let run: RunDto;
    let stats: GenerationStatsDto[];
    try {
      [run, stats] = await Promise.all([getRun(id), generations(id)]);
    } catch (e) {
      if (gone()) return;
      fill(el, h('p', { class: 'form-error', role: 'alert', 'data-testid': 'run-error' }, e instanceof ApiError && e.status === 404 ? `There is no run ${id}.` : String((e as Error).message)));
      return;
    }
    if (gone()) return;
    const plan = run.params;
    const gallery = galleryNoteOf(run.note);

    const title = h('h2', {}, `Run #${run.id}`, gallery && ` · ${gallery.title}`);
    const intro =
      gallery &&
      h(
        'section',
        { class: 'gallery-intro', 'data-testid': 'gallery-intro' },
        h('span', { class: 'badge gallery' }, 'gallery'),
        ' ',
        gallery.description,
        h('p', { class: 'muted' }, `${EXCERPT_SENTENCE} The chart and the statistics are those of the whole run.`),
      );
    const badge = h('span', { class: `badge ${run.status}`, 'data-testid': 'run-status' }, run.status);
    const live = h('span', { class: 'live', 'data-testid': 'live-state' });
    const note = h('p', { class: 'note', 'data-testid': 'run-note', hidden: true });
    const pause = h('button', { type: 'button', 'data-testid': 'run-pause' }, 'Pause');
    const resume = h('button', { type: 'button', 'data-testid': 'run-resume' }, 'Resume');
    const stop = h('button', { type: 'button', 'data-testid': 'run-stop', class: 'danger' }, 'Stop');
    // no client-side bounds beyond a number: the server's rules (more than the run's count, the caps) and its message decide
    const extendInput = h('input', { type: 'number', step: 1, value: plan.generations + EXTEND_BY, 'data-testid': 'run-extend-generations', 'aria-label': 'generation to breed on to' });
    const extendButton = h('button', { type: 'submit', 'data-testid': 'run-extend', title: 'breed the run on to this generation' }, '▶');
    const extendError = h('span', { class: 'form-error', 'data-testid': 'run-extend-error', role: 'alert', hidden: true });
    const extend = h(
      'form',
      { class: 'extend', 'data-testid': 'run-extend-form', novalidate: true, hidden: true },
      h('label', {}, 'breed on to generation ', extendInput),
      extendButton,
      extendError,
    );
    const progress = progressView(plan.generations, plan.population);
    const chart = svg('svg', { class: 'chart', 'data-testid': 'chart', role: 'img', 'aria-label': 'score per generation: mean ± standard deviation and best' });
    const best = h('div', { 'data-testid': 'best-panel' });
    const top = h('div', { 'data-testid': 'top-panel' });
    const facts = h(
      'dl',
      { class: 'facts' },
      ...([
        ['preset', run.preset],
        ['seed', run.seed],
        ['population', plan.population],
        ['generations', plan.generations],
        ['elite', plan.elite],
        ['screening f_min', plan.minScore ?? 'none'],
        ['evaluation', `${plan.fitness.baseSeconds} s`],
        ['timestep', `${plan.sim.dt} s`],
        ['selection', plan.selection.kind],
        ['started', when(run.createdAt)],
      ] as const).flatMap(([k, v]) => [h('dt', {}, k), h('dd', {}, String(v))]),
    );
    const paramsJson = h('details', { class: 'params-json' }, h('summary', {}, 'all parameters'), h('pre', {}, JSON.stringify(run.params, null, 2)));

    fill(
      el,
      h('header', { class: 'run-head' }, title, badge, live, h('div', { class: 'controls' }, pause, resume, stop, extend)),
      intro,
      note,
      error,
      progress.el,
      h('section', { class: 'panel' }, h('h3', {}, 'Score per generation'), chart),
      h('section', { class: 'panel' }, h('h3', {}, 'Best creature of each generation'), best),
      h('section', { class: 'panel' }, h('h3', {}, gallery ? 'Top creatures in this excerpt' : 'Top creatures of the run'), top),
      h('section', { class: 'panel' }, h('h3', {}, 'Parameters'), facts, paramsJson),
    );

    const showStatus = (r: RunDto) => {
      run = r;
      badge.textContent = r.status;
      badge.className = `badge ${r.status}`;
      el.setAttribute('data-status', r.status);
      pause.disabled = r.status !== 'running';
      resume.disabled = !(r.status === 'paused' || r.status === 'failed');
      stop.disabled = TERMINAL.has(r.status) && r.status !== 'failed';
      // a gallery run is an excerpt, too few creatures to breed on from (the server refuses it too)
      extend.hidden = !EXTENDABLE.has(r.status) || gallery !== null;
      // a gallery run's note is its title and description, shown above
      note.hidden = !r.note || gallery !== null;
      note.textContent = r.note ?? '';
      progress.status(r, stats.filter((s) => s.complete).length);
    };
    const showStats = (s: GenerationStatsDto[]) => {
      stats = s;
      renderChart(chart, s, plan.generations);
      renderBestByGeneration(best, run.id, s);
      progress.status(run, s.filter((x) => x.complete).length);
    };
    // Responses can come back out of order: only the latest reload, started after the last action's answer, is shown
    // (a reload sent before a pause would otherwise show the run running again after the pause was shown).
    let latest = 0;
    const reload = async () => {
      const mine = ++latest;
      try {
        const [r, s, t] = await Promise.all([getRun(id), generations(id), topCreatures(id, 10)]);
        if (gone() || mine !== latest) return;
        if (r.params.generations !== plan.generations) {
          hooks.onChange(r);
          rebuild();
          return;
        }
        showStats(s);
        showStatus(r);
        renderTop(top, id, t);
        if (r.progress && r.status === 'running') progress.update(r.progress);
        hooks.onChange(r);
        if (TERMINAL.has(r.status)) stream?.close();
        else stream?.open();
      } catch (e) {
        if (!gone() && mine === latest) showError(e);
      }
    };
    /** An action's answer is newer than any reload still in flight. */
    const showAnswer = (r: RunDto) => {
      latest++;
      showStatus(r);
    };
    const scheduleReload = () => {
      clearTimeout(reloadTimer);
      reloadTimer = setTimeout(reload, 150);
    };

    stream = runEvents(id, live, {
      snapshot: (e) => {
        if (e.progress) progress.update(e.progress);
        if (e.status !== run.status || e.missed) scheduleReload();
      },
      progress: (p) => progress.update(p),
      generation: (g) => {
        progress.update(g);
        scheduleReload();
      },
      status: (e) => {
        if (e.status !== run.status) scheduleReload();
      },
      error: showError,
    });

    const act = (action: 'pause' | 'resume' | 'stop') => async () => {
      if (action === 'stop' && !confirm(`Stop run ${id}? A stopped run cannot be resumed.`)) return;
      for (const b of [pause, resume, stop]) b.disabled = true;
      error.hidden = true;
      try {
        showAnswer(await runAction(id, action));
      } catch (e) {
        showError(e);
      }
      await reload();
    };
    extend.addEventListener('submit', async (e) => {
      e.preventDefault();
      const say = (message: string) => {
        extendError.textContent = message;
        extendError.hidden = false;
      };
      // an entry the number input cannot read is "" here: said so, rather than sent as 0
      if (extendInput.value.trim() === '') return say('enter the generation to breed the run on to');
      extendButton.disabled = true;
      extendError.hidden = true;
      error.hidden = true;
      try {
        showAnswer(await extendRun(id, Number(extendInput.value)));
      } catch (err) {
        say(err instanceof Error ? err.message : String(err));
      }
      extendButton.disabled = false;
      // the raised count makes reload() build the view again, with the new plan
      await reload();
    });
    pause.addEventListener('click', act('pause'));
    resume.addEventListener('click', act('resume'));
    stop.addEventListener('click', act('stop'));

    showStats(stats);
    showStatus(run);
    if (run.progress) progress.update(run.progress);
    void reload();
  };
  const rebuild = () => {
    clearTimeout(reloadTimer);
    stream?.dispose();
    stream = null;
    void build();
  };
  void build();

  return {
    el,
    dispose() {
      disposed = true;
      clearTimeout(reloadTimer);
      stream?.dispose();
    },
  };
}

