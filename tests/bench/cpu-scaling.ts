/**
 * How much two threads of plain CPU work get out of this machine against one:
 * `node --import tsx tests/bench/cpu-scaling.ts`. Each thread runs the same
 * fixed integer workload (no memory traffic, no I/O, no shared state); the
 * ratio of the two-thread throughput to the one-thread throughput is the
 * ceiling for any worker pool here, to set against the evolution benchmark's
 * parallel efficiency. Run it on an otherwise idle machine.
 */
import { Worker } from 'node:worker_threads';

const WORK = `
const { parentPort } = require('node:worker_threads');
let x = 123456789 | 0;
const t = performance.now();
for (let i = 0; i < 400_000_000; i++) { x ^= x << 13; x ^= x >>> 17; x ^= x << 5; }
parentPort.postMessage({ ms: performance.now() - t, x });
`;

function one(): Promise<number> {
  return new Promise((resolve, reject) => {
    const w = new Worker(WORK, { eval: true });
    w.once('message', (m: { ms: number }) => {
      resolve(m.ms);
      void w.terminate();
    });
    w.once('error', reject);
  });
}

const single = await one();
const pair = await Promise.all([one(), one()]);
const slowest = Math.max(...pair);
const speedup = (2 * single) / slowest;
console.log(JSON.stringify({ oneThreadMs: single, twoThreadsMs: pair, speedup, efficiency: speedup / 2 }));
