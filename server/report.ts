/**
 * `./bin/upright report RUN_ID [--db PATH] [--out DIR] [--generation K]`:
 * the figures and numbers of docs/RESULTS.md, regenerated from the archive.
 * Writes summary.json, scores.png (mean ± sd and best per generation, like
 * the paper's Figures 4 and 6) and contributions.png (generation-0
 * ancestors' score against their contribution to the fittest creature of
 * generation K, like Figures 1 and 3). PNGs are SVG drawn by headless
 * Chromium (Debian's /usr/bin/chromium, or CHROMIUM_PATH).
 */
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Archive } from './archive.ts';
import { Pedigree, effectiveNumber } from '../shared/genealogy.ts';

interface Series {
  x: number[];
  mean: number[];
  sd: number[];
  best: number[];
}

const esc = (s: string) => s.replace(/&/g, '&amp;').replace(/</g, '&lt;');

function niceTicks(lo: number, hi: number, n = 5): number[] {
  const span = hi - lo || 1;
  const step = 10 ** Math.floor(Math.log10(span / n));
  const mult = [1, 2, 5, 10].find((m) => span / (m * step) <= n) ?? 10;
  const s = mult * step;
  const out: number[] = [];
  for (let v = Math.ceil(lo / s) * s; v <= hi + 1e-12; v += s) out.push(Number(v.toPrecision(12)));
  return out;
}

function frame(title: string, xl: string, yl: string, xr: [number, number], yr: [number, number], body: (sx: (x: number) => number, sy: (y: number) => number) => string): string {
  const W = 800, H = 480, L = 70, R = 20, T = 40, B = 50;
  const sx = (x: number) => L + ((x - xr[0]) / (xr[1] - xr[0] || 1)) * (W - L - R);
  const sy = (y: number) => H - B - ((y - yr[0]) / (yr[1] - yr[0] || 1)) * (H - T - B);
  const xt = niceTicks(xr[0], xr[1]).map((v) => `<line x1="${sx(v)}" y1="${H - B}" x2="${sx(v)}" y2="${H - B + 5}" stroke="#333"/><text x="${sx(v)}" y="${H - B + 20}" text-anchor="middle">${v}</text>`);
  const yt = niceTicks(yr[0], yr[1]).map((v) => `<line x1="${L - 5}" y1="${sy(v)}" x2="${W - R}" y2="${sy(v)}" stroke="#ddd"/><text x="${L - 8}" y="${sy(v) + 4}" text-anchor="end">${v}</text>`);
  return `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" font-family="sans-serif" font-size="13">
<rect width="100%" height="100%" fill="white"/>
<text x="${W / 2}" y="24" text-anchor="middle" font-size="16">${esc(title)}</text>
${yt.join('')}${xt.join('')}
<line x1="${L}" y1="${H - B}" x2="${W - R}" y2="${H - B}" stroke="#333"/><line x1="${L}" y1="${T}" x2="${L}" y2="${H - B}" stroke="#333"/>
<text x="${W / 2}" y="${H - 10}" text-anchor="middle">${esc(xl)}</text>
<text x="18" y="${H / 2}" text-anchor="middle" transform="rotate(-90 18 ${H / 2})">${esc(yl)}</text>
${body(sx, sy)}
</svg>`;
}

export function scoresSvg(title: string, s: Series): string {
  const lo = Math.min(0, ...s.mean.map((m, i) => m - s.sd[i]));
  const hi = Math.max(...s.best, ...s.mean.map((m, i) => m + s.sd[i]), 1e-9);
  return frame(title, 'generation', 'fitness', [Math.min(...s.x), Math.max(...s.x, 1)], [lo, hi], (sx, sy) => {
    const band = [...s.x.map((x, i) => `${sx(x)},${sy(s.mean[i] + s.sd[i])}`), ...s.x.map((x, i) => `${sx(x)},${sy(s.mean[i] - s.sd[i])}`).reverse()].join(' ');
    const line = (ys: number[]) => s.x.map((x, i) => `${sx(x)},${sy(ys[i])}`).join(' ');
    return `<polygon points="${band}" fill="#8ab4f8" opacity="0.45"/>
<polyline points="${line(s.mean)}" fill="none" stroke="#1a56c4" stroke-width="2.5"/>
<polyline points="${line(s.best)}" fill="none" stroke="#c2185b" stroke-width="1.5" stroke-dasharray="5 3"/>
<rect x="90" y="50" width="190" height="58" fill="white" stroke="#999"/>
<line x1="100" y1="66" x2="130" y2="66" stroke="#1a56c4" stroke-width="2.5"/><text x="138" y="70">mean</text>
<rect x="100" y="76" width="30" height="10" fill="#8ab4f8" opacity="0.45"/><text x="138" y="86">± standard deviation</text>
<line x1="100" y1="98" x2="130" y2="98" stroke="#c2185b" stroke-dasharray="5 3"/><text x="138" y="102">best</text>`;
  });
}

export function contributionSvg(title: string, points: { fitness: number; contribution: number }[]): string {
  const xs = points.map((p) => p.fitness);
  const ys = points.map((p) => p.contribution);
  return frame(title, 'generation-0 score', 'contribution', [Math.min(0, ...xs), Math.max(...xs, 1e-9)], [0, Math.max(...ys, 1e-9)], (sx, sy) =>
    points.map((p) => `<circle cx="${sx(p.fitness)}" cy="${sy(p.contribution)}" r="4.5" fill="#2e7d32" opacity="0.75"/>`).join(''),
  );
}

async function rasterize(svgs: { file: string; svg: string }[]): Promise<void> {
  const { chromium } = await import('playwright-core');
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 800, height: 480 } });
    for (const { file, svg } of svgs) {
      await page.setContent(`<html><body style="margin:0">${svg}</body></html>`);
      await page.screenshot({ path: file, clip: { x: 0, y: 0, width: 800, height: 480 } });
    }
  } finally {
    await browser.close();
  }
}

export async function writeReport(archive: Archive, runId: number, outDir: string, opts: { generation?: number; png?: boolean } = {}) {
  const run = archive.getRun(runId);
  if (!run) throw new Error(`no run ${runId}`);
  const { params } = run;
  const stats = archive.generationStats(runId).filter((s) => s.complete);
  if (stats.length === 0) throw new Error(`run ${runId} has no complete generation yet`);
  const pedigree = new Pedigree(archive.pedigree(runId));
  const last = stats[stats.length - 1].generation;
  const k = opts.generation ?? last;
  const fittest = stats.find((s) => s.generation === k)?.bestCreatureId ?? null;
  const gen0 = new Map(archive.creaturesOf(runId, 0).map((c) => [c.id, c.fitness]));
  const contributions = fittest !== null && k > 0 ? pedigree.contributions(fittest, 0, 'pedigree') : new Map<number, number>();
  const points = [...contributions.entries()].map(([id, contribution]) => ({ id, fitness: gen0.get(id) ?? 0, contribution })).sort((a, b) => b.contribution - a.contribution);
  const best = stats.map((s) => {
    const c = s.bestCreatureId === null ? null : archive.getCreature(s.bestCreatureId);
    return c && { generation: s.generation, id: c.id, fitness: c.fitness, area: c.area, damage: c.damage, limbs: c.limbs, flags: c.flags, gait: c.gait, operator: c.operator };
  });
  const summary = {
    run: { id: run.id, preset: run.preset, seed: run.seed, status: run.status, population: params.population, elite: params.elite, generations: params.generations, minScore: params.minScore },
    screening: stats[0].screeningTries === null ? null : { tries: stats[0].screeningTries, accepted: params.population, mean: stats[0].screeningMean, sd: stats[0].screeningSd },
    generations: stats.map((s) => ({ generation: s.generation, mean: s.mean, sd: s.sd, best: s.best, bestCreatureId: s.bestCreatureId, beta: s.beta })),
    best,
    contributionsToFittest: { generation: k, creature: fittest, contributors: points.length, effectiveAncestors: effectiveNumber(contributions), top: points.slice(0, 10) },
    convergence: pedigree.convergence(new Map(stats.filter((s) => s.bestCreatureId !== null).map((s) => [s.generation, s.bestCreatureId!]))),
  };
  mkdirSync(outDir, { recursive: true });
  writeFileSync(join(outDir, 'summary.json'), JSON.stringify(summary, null, 1) + '\n');
  const series: Series = { x: stats.map((s) => s.generation), mean: stats.map((s) => s.mean), sd: stats.map((s) => s.sd), best: stats.map((s) => s.best) };
  const figures = [
    { file: join(outDir, 'scores.png'), svg: scoresSvg(`run ${run.id} (${run.preset}): score per generation`, series) },
    ...(points.length ? [{ file: join(outDir, 'contributions.png'), svg: contributionSvg(`generation-0 contributors to the fittest of generation ${k} (${points.length})`, points) }] : []),
  ];
  for (const f of figures) writeFileSync(f.file.replace(/\.png$/, '.svg'), f.svg);
  if (opts.png !== false) await rasterize(figures);
  return summary;
}
