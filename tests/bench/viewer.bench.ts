/**
 * Viewer benchmark (prints JSON, asserts nothing):
 *   node --import tsx tests/bench/viewer.bench.ts [--seconds 20] [--reps 3] [--client DIR]
 *
 * On one fixed creature (the first random genome of seed 4242 with 9 limbs,
 * the core bench's 9-limb reference) evaluated for --seconds:
 *   node.simSecondsPerSecond        shared/simulate.ts evaluate() in Node (the worker's rate)
 *   chromium.maxSpeed                the viewer at "max" fast-forward: the real frame loop, drawing
 *   chromium.stepsOnly               the viewer's replay run to the end without drawing (hook finish())
 *   chromium.firstFrameMs            opening the self-contained link → first frame drawn
 *                                   (performance.now() at the first render, i.e. since navigation start)
 * Chromium is headless with software WebGL (SwiftShader), so drawing costs
 * more than on a machine with a GPU.
 */
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { loadNodeEngine } from '../../server/node-engine.ts';
import { develop } from '../../shared/develop.ts';
import type { Genome } from '../../shared/genome.ts';
import { encodeLinkFragment } from '../../shared/links.ts';
import { evaluationParams } from '../../shared/params.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { evaluate } from '../../shared/simulate.ts';
import { buildClient } from '../../server/build-client.ts';
import { launchWebGLChromium, viewerState } from '../helpers/viewer-browser.ts';
import { serveDirectory } from '../helpers/viewer-server.ts';

const { values } = parseArgs({ options: { seconds: { type: 'string' }, reps: { type: 'string' }, client: { type: 'string' } } });
const seconds = Number(values.seconds ?? 20);
const reps = Number(values.reps ?? 3);

const median = (xs: number[]) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const round = (x: number, d = 1) => Math.round(x * 10 ** d) / 10 ** d;

const engine = await loadNodeEngine('simd-compat');
let genome: Genome | null = null;
for (let i = 0; !genome; i++) {
  const g = randomGenome(Rng.from(4242, i), engine.kernel).genome;
  if (develop(g, engine.kernel).limbs.length === 9) genome = g;
}
const params = evaluationParams({ fitness: { baseSeconds: seconds, perGenerationSeconds: 0 } });

// Node: the worker's rate, after a warm-up evaluation
evaluate(engine, genome, params);
const nodeRates: number[] = [];
let reference = evaluate(engine, genome, params);
for (let r = 0; r < reps; r++) {
  const t0 = performance.now();
  reference = evaluate(engine, genome, params);
  nodeRates.push(reference.simSeconds / ((performance.now() - t0) / 1000));
}

const tmp = mkdtempSync(join(tmpdir(), 'upright-viewer-bench-'));
const clientDir = values.client ?? join(tmp, 'client');
if (!values.client) await buildClient(clientDir);
const server = await serveDirectory(clientDir);
const browser = await launchWebGLChromium();
const url = `${server.url}/viewer.html#${encodeLinkFragment({ genome, evaluation: params, score: reference.fitness })}`;

const firstFrame: number[] = [];
const maxSpeed: { rate: number; fps: number }[] = [];
const stepsOnly: number[] = [];
let verdict = '';
try {
  for (let r = 0; r < reps; r++) {
    // a fresh context each time: nothing cached from the previous load
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    await page.goto(url);
    if ((await viewerState(page, 120_000)) !== 'ready') throw new Error(String(await page.evaluate(() => window.__viewer?.error)));
    await page.waitForFunction(() => window.__viewer!.firstFrameMs !== null);
    firstFrame.push(await page.evaluate(() => window.__viewer!.firstFrameMs!));

    // (no named functions inside page code: tsx would wrap them in a helper the page does not have)
    maxSpeed.push(
      await page.evaluate(async () => {
        const v = window.__viewer!;
        v.pause();
        v.restart();
        v.setSpeed('max');
        const frames0 = v.frames;
        const t0 = performance.now();
        v.play();
        while (!v.finished) await new Promise((r) => requestAnimationFrame(r));
        const wall = (performance.now() - t0) / 1000;
        return { rate: (v.step * v.dt) / wall, fps: (v.frames - frames0) / wall };
      }),
    );
    const only = await page.evaluate(() => {
      const v = window.__viewer!;
      v.pause();
      v.restart();
      const t0 = performance.now();
      v.finish();
      return (v.step * v.dt) / ((performance.now() - t0) / 1000);
    });
    stepsOnly.push(only);
    verdict = (await page.getByTestId('replay-status').textContent()) ?? '';
    await context.close();
  }
} finally {
  await browser.close();
  await server.close();
  rmSync(tmp, { recursive: true, force: true });
}

process.stdout.write(
  JSON.stringify(
    {
      creature: { seed: 4242, limbs: 9, simSeconds: reference.simSeconds, steps: reference.steps, dt: params.sim.dt, flags: reference.flags },
      reps,
      node: { simSecondsPerSecond: round(median(nodeRates)), all: nodeRates.map((x) => round(x)) },
      chromium: {
        maxSpeed: {
          simSecondsPerSecond: round(median(maxSpeed.map((m) => m.rate))),
          framesPerSecond: round(median(maxSpeed.map((m) => m.fps))),
          all: maxSpeed.map((m) => round(m.rate)),
        },
        stepsOnly: { simSecondsPerSecond: round(median(stepsOnly)), all: stepsOnly.map((x) => round(x)) },
        firstFrameMs: { median: round(median(firstFrame), 0), all: firstFrame.map((x) => round(x, 0)) },
        maxSpeedVsNode: round(median(maxSpeed.map((m) => m.rate)) / median(nodeRates), 2),
        replayStatus: verdict,
      },
    },
    null,
    2,
  ) + '\n',
);
