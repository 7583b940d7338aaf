/**
 * How much two threads get out of this machine against one, per kind of work:
 * `node --import tsx tests/bench/cpu-scaling.ts [--workload alu|memory|simulation|all]`.
 *
 *   alu         six independent integer chains: pure compute, no memory traffic
 *   memory      random increments over a 16 MB array: misses the 2 MB L2
 *   simulation  24 seeded random creatures evaluated in full (7.5 s, Rapier + kernel)
 *
 * Each thread runs the same fixed work; efficiency = (2 × one-thread time) /
 * (two-thread time) / 2. The simulation figure is the ceiling for the worker
 * pool (compare `npm run bench:evolve`). Run it on an otherwise idle machine.
 */
import { parseArgs } from 'node:util';
import { Worker } from 'node:worker_threads';
import { fileURLToPath } from 'node:url';

const ALU = `
let a = 1 | 0, b = 2 | 0, c = 3 | 0, d = 4 | 0, e = 5 | 0, f = 6 | 0;
for (let i = 0; i < 150_000_000; i++) {
  a ^= a << 13; b ^= b << 13; c ^= c << 13; d ^= d << 13; e ^= e << 13; f ^= f << 13;
  a ^= a >>> 17; b ^= b >>> 17; c ^= c >>> 17; d ^= d >>> 17; e ^= e >>> 17; f ^= f >>> 17;
  a ^= a << 5; b ^= b << 5; c ^= c << 5; d ^= d << 5; e ^= e << 5; f ^= f << 5;
}
sink = a ^ b ^ c ^ d ^ e ^ f;`;
const MEMORY = `
const n = 16 * 262144, arr = new Int32Array(n);
let x = 123456789 | 0, s = 0;
for (let i = 0; i < 60_000_000; i++) { x ^= x << 13; x ^= x >>> 17; x ^= x << 5; s += arr[(x >>> 0) % n]++; }
sink = s;`;
const wrap = (body: string) => `
const { parentPort } = require('node:worker_threads');
let sink = 0;
const t = performance.now();
${body}
parentPort.postMessage(performance.now() - t);`;

const here = fileURLToPath(new URL('.', import.meta.url));
const SIMULATION = `
const { parentPort } = require('node:worker_threads');
(async () => {
  const { register } = await import('tsx/esm/api');
  register();
  const { loadNodeEngine } = await import(${JSON.stringify(here + '../../server/node-engine.ts')});
  const { evaluate } = await import(${JSON.stringify(here + '../../shared/simulate.ts')});
  const { evaluationParams } = await import(${JSON.stringify(here + '../../shared/params.ts')});
  const { randomGenome } = await import(${JSON.stringify(here + '../../shared/random-genome.ts')});
  const { Rng } = await import(${JSON.stringify(here + '../../shared/rng.ts')});
  const e = await loadNodeEngine('simd-compat');
  const genomes = Array.from({ length: 24 }, (_, i) => randomGenome(Rng.from(4242, i), e.kernel).genome);
  const p = evaluationParams();
  evaluate(e, genomes[0], p); // warm-up
  const t = performance.now();
  for (const g of genomes) evaluate(e, g, p);
  parentPort.postMessage(performance.now() - t);
})();`;

const WORKLOADS: Record<string, string> = { alu: wrap(ALU), memory: wrap(MEMORY), simulation: SIMULATION };

function run(code: string): Promise<number> {
  return new Promise((resolve, reject) => {
    const w = new Worker(code, { eval: true });
    w.once('message', (ms: number) => {
      resolve(ms);
      void w.terminate();
    });
    w.once('error', reject);
  });
}

const { values } = parseArgs({ options: { workload: { type: 'string' } } });
const chosen = values.workload ?? 'all';
if (chosen !== 'all' && !(chosen in WORKLOADS)) throw new Error(`--workload must be one of ${Object.keys(WORKLOADS).join(', ')}, all`);
for (const name of chosen === 'all' ? Object.keys(WORKLOADS) : [chosen]) {
  const one = await run(WORKLOADS[name]);
  const two = await Promise.all([run(WORKLOADS[name]), run(WORKLOADS[name])]);
  const efficiency = (2 * one) / Math.max(...two) / 2;
  console.log(JSON.stringify({ workload: name, oneThreadMs: Math.round(one), twoThreadsMs: two.map(Math.round), efficiency: Number(efficiency.toFixed(3)) }));
}
