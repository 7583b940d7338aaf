/**
 * The dashboard in headless Chromium (Debian's /usr/bin/chromium through
 * playwright-core; no browser is downloaded) against a real server with the
 * built client: start a quick run from the form, watch the progress bar and
 * the chart advance, open the best creature in the viewer, breed a finished
 * run on.
 */
import { join } from 'node:path';
import type { Browser } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createServer, type UprightServer } from '../server/app.ts';
import { builtClient } from './helpers/client-build.ts';
import { InlineEvaluator } from '../server/evaluator.ts';
import { chromiumAvailable, collectPageErrors, drawnPictures, launchChromium } from './helpers/browser.ts';
import { call, tempDir, waitFor } from './helpers/server.ts';
import { GAIT_CLASSES } from '../shared/gait.ts';

const tmp = tempDir('upright-dashboard-');
let server: UprightServer;
let browser: Browser;

beforeAll(async () => {
  const clientDir = await builtClient();
  server = await createServer({ db: join(tmp.dir, 'dashboard.db'), port: 0, evaluator: new InlineEvaluator(), clientDir });
  browser = await launchChromium();
}, 180_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
  tmp.remove();
});

/** Page errors, less the event stream the page closes itself (leaving the page, or the run ended) and the gait classes still loading when the page is left. */
const unexpected = (errors: string[]) => errors.filter((e) => !/\/api\/(runs\/\d+\/events|creatures\/\d+\/gait) net::ERR_ABORTED/.test(e));

interface Seen {
  phase: string | null;
  generation: number;
  evaluated: number;
  points: number;
}

describe.runIf(chromiumAvailable())('the dashboard', () => {
  it('starts a quick run from the form, shows its progress and chart advancing, and links its best creature to the viewer', async () => {
    const page = await browser.newPage({ viewport: { width: 1280, height: 1000 } });
    const errors = collectPageErrors(page);
    page.on('response', (r) => {
      if (r.status() >= 400) errors.push(`${r.status()} ${r.url()}`);
    });
    await page.goto(`${server.url}/`);
    const form = page.getByTestId('new-run-form');
    await form.waitFor();
    expect(await page.getByTestId('preset-select').locator('option').allTextContents()).toEqual(['paper-a', 'paper-b', 'paper-plain', 'upright', 'paper-b-feet', 'paper-b-two-feet', 'paper-b-feet-upright', 'paper-b-head-on-top', 'paper-b-capped', 'paper-b-capped-two-feet', 'paper-b-ends-on-feet', 'paper-b-two-feet-start', 'paper-b-one-foot', 'paper-b-alternate', 'paper-b-feet-only', 'paper-b-feet-time', 'quick']);
    // the parameter panel shows the preset's values, and follows a change of preset
    await page.getByTestId('preset-select').selectOption('paper-b');
    expect(await page.getByTestId('param-population').inputValue()).toBe('1000');
    await page.getByTestId('preset-select').selectOption('quick');
    expect(await page.getByTestId('param-population').inputValue()).toBe('12');
    expect(await page.getByTestId('param-baseSeconds').inputValue()).toBe('2');
    // the world authors-ode is ODE's: the engine menu says so, and back in the metric world, Rapier
    await page.getByTestId('world-select').selectOption('authors-ode');
    expect(await page.locator('select[name="engine"]').inputValue()).toBe('ode');
    await page.getByTestId('world-select').selectOption('metric');
    expect(await page.locator('select[name="engine"]').inputValue()).toBe('rapier');

    // a bad value is refused in the page, naming the field, before anything is sent
    await page.getByTestId('param-population').fill('1');
    await page.getByTestId('new-run-submit').click();
    await expect.poll(() => page.getByTestId('new-run-error').textContent()).toMatch(/population/);
    expect((await call(server.url, 'GET', '/api/runs')).body).toEqual([]);

    await page.getByTestId('param-population').fill('6');
    await page.getByTestId('param-generations').fill('2');
    await page.getByTestId('param-seed').fill('21');
    await page.getByTestId('new-run-submit').click();
    await page.waitForURL(/\?run=\d+$/);
    const runId = Number(new URL(page.url()).searchParams.get('run'));
    const run = (await call(server.url, 'GET', `/api/runs/${runId}`)).body;
    expect(run).toMatchObject({ preset: 'quick', seed: 21, params: { population: 6, generations: 2 } });
    // the engine menu showed the preset's own (Rapier, by its absence): it was no change, and none was sent
    expect(run.params.sim.engine).toBeUndefined();

    // record every change of the progress bar and the chart as it happens
    await page.getByTestId('progress').waitFor();
    await page.evaluate(() => {
      const w = window as unknown as { seen: Seen[] };
      w.seen = [];
      const progress = document.querySelector('[data-testid="progress"]')!;
      const chart = document.querySelector('[data-testid="chart"]')!;
      const record = () =>
        w.seen.push({
          phase: progress.getAttribute('data-phase'),
          generation: Number(progress.getAttribute('data-generation') ?? -1),
          evaluated: Number(progress.getAttribute('data-evaluated') ?? 0),
          points: Number(chart.getAttribute('data-points') ?? 0),
        });
      record();
      new MutationObserver(record).observe(progress, { attributes: true });
      new MutationObserver(record).observe(chart, { attributes: true });
    });
    await page.locator('[data-testid="run-view"][data-status="finished"]').waitFor({ timeout: 120_000 });
    await expect.poll(() => page.getByTestId('chart').getAttribute('data-points')).toBe('3');
    const seen = (await page.evaluate(() => (window as unknown as { seen: Seen[] }).seen)) as Seen[];

    // the bar counted creatures up within generations, the chart gained points one generation at a time
    const counts = seen.filter((s) => s.phase === 'generation').map((s) => `${s.generation}:${s.evaluated}`);
    expect(new Set(counts).size, JSON.stringify(seen)).toBeGreaterThanOrEqual(3);
    const points = [...new Set(seen.map((s) => s.points))];
    expect(points.length, JSON.stringify(seen)).toBeGreaterThanOrEqual(2);
    for (let i = 1; i < points.length; i++) expect(points[i]).toBeGreaterThan(points[i - 1]);
    expect(points.at(-1)).toBe(3);
    const text = await page.getByTestId('progress-text').textContent();
    expect(text).toBe('finished');
    expect(await page.getByTestId('run-progress-text').textContent()).toMatch(/^3 of 3 generations done/);
    // the chart has its mean ± sd band and best line; the buttons follow the status
    for (const id of ['chart-band', 'chart-mean', 'chart-best']) expect(await page.getByTestId(id).getAttribute('d')).toMatch(/^M[\d.]+,[\d.]+ L/);
    expect(await page.getByTestId('run-pause').isDisabled()).toBe(true);
    expect(await page.getByTestId('run-resume').isDisabled()).toBe(true);
    // the run is in the list
    await expect.poll(() => page.locator(`[data-testid="run-row"][data-run-id="${runId}"]`).getAttribute('data-status')).toBe('finished');
    // and it counts generations as the progress line does ("3 of 3 generations done" once read "2 / 2" there)
    const row = page.locator(`[data-testid="run-row"][data-run-id="${runId}"] [data-testid="run-generations"]`);
    await expect.poll(() => row.textContent()).toBe('3 / 3');
    expect(await row.getAttribute('title')).toBe('3 of 3 generations done (0–2)');

    // the best creature of each generation, linked to the viewer and the genealogy page
    const gens = (await call(server.url, 'GET', `/api/runs/${runId}/generations`)).body as { generation: number; bestCreatureId: number }[];
    const links = page.locator('[data-testid="best-creatures"] [data-testid="best-creature-link"]');
    await expect.poll(() => links.count()).toBe(3);
    const last = gens.at(-1)!;
    const best = page.locator(`[data-testid="best-creatures"] [data-testid="best-creature-link"][data-generation="${last.generation}"]`);
    expect(await best.getAttribute('href')).toBe(`/c/${runId}/${last.bestCreatureId}`);
    expect(await page.locator(`[data-testid="genealogy-link"][data-creature="${last.bestCreatureId}"]`).first().getAttribute('href')).toBe(
      `genealogy.html?creature=${last.bestCreatureId}`,
    );

    // numbers never wrap inside themselves
    for (const td of await page.locator('[data-testid="best-creatures"] td.num').all()) expect(await td.evaluate((e) => getComputedStyle(e).whiteSpace)).toBe('nowrap');

    // each row's gait class, from a replay on the server, as the API gives it
    expect(await page.locator('[data-testid="best-creatures"] thead th').allTextContents()).toContain('gait');
    const gaitOf = (table: string, id: number) => page.locator(`[data-testid="${table}"] [data-testid="gait-cell"][data-creature="${id}"]`);
    await expect.poll(() => gaitOf('best-creatures', last.bestCreatureId).getAttribute('data-gait'), { timeout: 60_000 }).toMatch(/^[a-z]+$/);
    const api = (await call(server.url, 'GET', `/api/creatures/${last.bestCreatureId}/gait`)).body;
    expect(GAIT_CLASSES).toContain(api.gait.class);
    expect(await gaitOf('best-creatures', last.bestCreatureId).textContent()).toBe(api.gait.class);
    expect(await gaitOf('best-creatures', last.bestCreatureId).getAttribute('title')).toMatch(new RegExp(`^${api.gait.class}: head on top \\d+ % of the time`));
    const top = page.locator('[data-testid="top-creatures"] [data-testid="gait-cell"]');
    await top.last().scrollIntoViewIfNeeded();
    await expect.poll(async () => (await top.evaluateAll((tds) => tds.map((td) => td.getAttribute('data-gait')))).every((g) => GAIT_CLASSES.includes(g as never)), { timeout: 60_000 }).toBe(true);
    // each best creature has a picture, drawn here in the browser from its replay, which plays on hover
    await page.locator('[data-testid="best-creatures"]').scrollIntoViewIfNeeded();
    const pictures = await drawnPictures(page, 'best-creatures');
    expect(pictures.map((p) => p.creature)).toEqual([...gens].reverse().map((g) => g.bestCreatureId));
    for (const p of pictures) expect(p.coloured, `creature ${p.creature}: its head and limbs`).toBeGreaterThan(30);
    const picture = page.locator('[data-testid="best-creatures"] [data-testid="creature-picture"]').first();
    await picture.hover();
    await expect.poll(() => picture.getAttribute('data-frame')).not.toBeNull();
    page.on('response', (r) => {
      if (r.url().includes('/gait')) errors.push(`asked again: ${r.url()}`); // known classes are not asked for again
    });
    await page.mouse.wheel(0, -2000);

    await best.click();
    await page.waitForURL(new RegExp(`/c/${runId}/${last.bestCreatureId}$`));
    expect(new URL(page.url()).pathname).toBe(`/c/${runId}/${last.bestCreatureId}`);
    const status = page.getByTestId('replay-status');
    await status.waitFor({ timeout: 60_000 });
    expect(await status.textContent()).toBeTruthy();
    // the viewer's gait panel gives the class the table gave
    await page.waitForFunction(() => window.__viewer?.state === 'ready');
    await page.evaluate(() => window.__viewer!.finish());
    await expect.poll(() => page.getByTestId('gait-class').getAttribute('data-gait')).toBe(api.gait.class);
    expect(unexpected(errors)).toEqual([]);
    await page.close();
  });

  it('breeds a finished run on from its page: the server\'s refusal shown inline, then the run running again to the new generation', async () => {
    const created = await call(server.url, 'POST', '/api/runs', { json: { preset: 'quick', population: 4, elite: 1, generations: 1, seed: 8 } });
    const id = created.body.id as number;
    await waitFor('the run to finish', async () => (await call(server.url, 'GET', `/api/runs/${id}`)).body.status === 'finished');
    const page = await browser.newPage();
    const errors = collectPageErrors(page);
    await page.goto(`${server.url}/?run=${id}`);
    await page.locator('[data-testid="run-view"][data-status="finished"]').waitFor();
    const input = page.getByTestId('run-extend-generations');
    await input.waitFor();
    expect(await input.inputValue()).toBe('11'); // the run's 1, and 10 more
    // every status the view shows from here on
    await page.evaluate(() => {
      const w = window as unknown as { statuses: string[] };
      const view = document.querySelector('[data-testid="run-view"]')!;
      w.statuses = [];
      new MutationObserver(() => w.statuses.push(view.getAttribute('data-status')!)).observe(view, { attributes: true, attributeFilter: ['data-status'] });
    });

    await input.fill('1');
    await page.getByTestId('run-extend').click();
    await expect.poll(() => page.getByTestId('run-extend-error').textContent()).toMatch(new RegExp(`generations must be more than run ${id}'s 1, got 1`));
    expect((await call(server.url, 'GET', `/api/runs/${id}`)).body).toMatchObject({ status: 'finished', params: { generations: 1 } });

    await input.fill('3');
    await page.getByTestId('run-extend').click();
    // built again for the new count: 4 generations (0–3), all done, and the control proposes 13
    await expect.poll(() => page.getByTestId('run-progress-text').textContent(), { timeout: 120_000 }).toMatch(/^4 of 4 generations done \(0–3\)/);
    await page.locator('[data-testid="run-view"][data-status="finished"]').waitFor();
    await expect.poll(() => page.getByTestId('chart').getAttribute('data-points')).toBe('4');
    expect(await page.getByTestId('run-extend-generations').inputValue()).toBe('13');
    expect(await page.getByTestId('run-extend-error').isHidden()).toBe(true);
    const statuses = (await page.evaluate(() => (window as unknown as { statuses: string[] }).statuses)) as string[];
    expect(statuses).toContain('running');
    expect(statuses.at(-1)).toBe('finished');
    expect((await call(server.url, 'GET', `/api/runs/${id}`)).body).toMatchObject({ status: 'finished', generationsDone: 4, params: { generations: 3 } });
    // the refusal asked for, which Chromium logs, and nothing else
    expect(unexpected(errors)).toEqual(['console.error: Failed to load resource: the server responded with a status of 400 (Bad Request)']);
    await page.close();
  });

  it('?run= that names no run says so instead of showing another run', async () => {
    const page = await browser.newPage();
    const errors = collectPageErrors(page);
    expect((await call(server.url, 'GET', '/api/runs')).body.length).toBeGreaterThan(0); // there is a run it could have shown
    await page.goto(`${server.url}/?run=abc`);
    await page.getByTestId('runs-list').waitFor();
    const note = page.getByTestId('run-param-error');
    await note.waitFor();
    expect(await note.textContent()).toMatch(/^“\?run=abc” is not a run/);
    expect(await page.getByTestId('run-view').count()).toBe(0);
    // a run chosen from the list replaces the note
    await page.getByTestId('run-link').first().click();
    await page.getByTestId('run-view').waitFor();
    expect(await note.count()).toBe(0);
    expect(unexpected(errors)).toEqual([]);
    await page.close();
  });

  it('a run page opened while the run evolves follows it, and its buttons pause, resume and stop it', async () => {
    // long enough that it is still evolving whatever the buttons take; it is stopped in the end
    const created = await call(server.url, 'POST', '/api/runs', { json: { preset: 'quick', population: 20, generations: 50, seed: 4 } });
    const id = created.body.id as number;
    expect((await call(server.url, 'POST', `/api/runs/${id}/pause`)).body.status).toBe('paused');
    const page = await browser.newPage();
    const errors = collectPageErrors(page);
    await page.goto(`${server.url}/?run=${id}`);
    const view = page.getByTestId('run-view');
    await page.locator('[data-testid="run-view"][data-status="paused"]').waitFor();
    expect(await view.getAttribute('data-run-id')).toBe(String(id));
    expect(await page.getByTestId('run-pause').isDisabled()).toBe(true);
    await page.getByTestId('run-resume').click();
    await page.locator('[data-testid="run-view"][data-status="running"]').waitFor();
    await page.locator('[data-testid="progress"][data-phase="generation"]').waitFor();
    expect(await page.getByTestId('run-extend-form').isHidden()).toBe(true); // a running run is not bred on
    const evaluated = Number(await page.getByTestId('progress').getAttribute('data-evaluated'));
    await waitFor('the bar to move', async () => Number(await page.getByTestId('progress').getAttribute('data-evaluated')) !== evaluated);
    await page.getByTestId('run-pause').click();
    await page.locator('[data-testid="run-view"][data-status="paused"]').waitFor();
    expect((await call(server.url, 'GET', `/api/runs/${id}`)).body).toMatchObject({ status: 'paused', active: false });
    expect(await page.getByTestId('run-extend-form').isVisible()).toBe(true);
    page.once('dialog', (d) => void d.accept());
    await page.getByTestId('run-stop').click();
    await page.locator('[data-testid="run-view"][data-status="stopped"]').waitFor();
    expect((await call(server.url, 'GET', `/api/runs/${id}`)).body.status).toBe('stopped');
    await expect.poll(() => page.locator(`[data-testid="run-row"][data-run-id="${id}"]`).getAttribute('data-status')).toBe('stopped');
    expect(await page.getByTestId('run-resume').isDisabled()).toBe(true);
    expect(unexpected(errors)).toEqual([]);
    await page.close();
  });

  it('a reload sent before a pause, answered after it, does not show the run running again', async () => {
    const created = await call(server.url, 'POST', '/api/runs', { json: { preset: 'quick', population: 20, generations: 50, seed: 5 } });
    const id = created.body.id as number;
    const page = await browser.newPage();
    const errors = collectPageErrors(page);
    await page.goto(`${server.url}/?run=${id}`);
    await page.locator('[data-testid="run-view"][data-status="running"]').waitFor();
    // hold the answer of the next GET /api/runs/ID (a generation's end sends one) until the pause is shown
    let release!: () => void;
    const released = new Promise<void>((r) => (release = r));
    let held: Promise<void> | undefined;
    let heldSeen!: () => void;
    const heldNow = new Promise<void>((r) => (heldSeen = r));
    await page.route(`**/api/runs/${id}`, async (route) => {
      if (route.request().method() !== 'GET' || held) return route.continue();
      const stale = await route.fetch();
      expect((await stale.json()).status).toBe('running');
      held = released.then(() => route.fulfill({ response: stale }));
      heldSeen();
    });
    await heldNow;
    // every status the view shows from here on, however briefly
    await page.evaluate(() => {
      const view = document.querySelector('[data-testid="run-view"]')!;
      const seen: string[] = [];
      (window as unknown as { seen: string[] }).seen = seen;
      new MutationObserver(() => seen.push(view.getAttribute('data-status') ?? '')).observe(view, { attributes: true, attributeFilter: ['data-status'] });
    });
    await page.getByTestId('run-pause').click();
    await page.locator('[data-testid="run-view"][data-status="paused"]').waitFor();
    release();
    await held;
    await page.waitForTimeout(1000);
    const seen = await page.evaluate(() => (window as unknown as { seen: string[] }).seen);
    expect(seen.slice(seen.indexOf('paused'))).toEqual(seen.slice(seen.indexOf('paused')).map(() => 'paused'));
    expect(await page.getByTestId('run-view').getAttribute('data-status')).toBe('paused');
    expect(await page.getByTestId('run-extend-form').isVisible()).toBe(true);
    expect(await page.getByTestId('run-resume').isDisabled()).toBe(false);
    expect(unexpected(errors)).toEqual([]);
    await page.close();
    await call(server.url, 'POST', `/api/runs/${id}/stop`);
  });

  it('shows generation-0 screening as tried and accepted, live', async () => {
    // a screening threshold few random creatures pass, so screening lasts while the page watches; stopped in the end
    const created = await call(server.url, 'POST', '/api/runs', { json: { preset: 'quick', population: 6, elite: 1, generations: 1, minScore: 0.5, seed: 6 } });
    const id = created.body.id as number;
    const page = await browser.newPage();
    const errors = collectPageErrors(page);
    await page.goto(`${server.url}/?run=${id}`);
    const progress = page.locator('[data-testid="progress"][data-phase="screening"]');
    await progress.waitFor();
    const tried = Number(await progress.getAttribute('data-tried'));
    await waitFor('more tries', async () => Number(await page.getByTestId('progress').getAttribute('data-tried')) > tried);
    const text = await page.getByTestId('progress-text').textContent();
    expect(text).toMatch(/^generation 0 screening: accepted \d\/6, tried \d+$/);
    const [, accepted, triedNow] = /accepted (\d)\/6, tried (\d+)/.exec(text!)!.map(Number);
    expect(triedNow).toBeGreaterThanOrEqual(accepted);
    expect(await page.getByTestId('progress-eta').textContent()).toMatch(/^ETA /);
    expect((await call(server.url, 'POST', `/api/runs/${id}/stop`)).body.status).toBe('stopped');
    await page.locator('[data-testid="run-view"][data-status="stopped"]').waitFor();
    expect(unexpected(errors)).toEqual([]);
    await page.close();
  });
});
