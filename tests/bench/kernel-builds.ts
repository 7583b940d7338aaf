/**
 * Two (or more) builds of the C kernel, timed on the same brains and inputs:
 * `node --import tsx tests/bench/kernel-builds.ts A.wasm B.wasm [--reps N]`
 * (e.g. wasm/kernel.wasm against `bash wasm/build.sh /tmp/k.wasm` with other flags).
 *
 * The brains of the first 24 viable random genomes of seed 4242; each step is fed
 * a random state with unit quaternions (200 per brain, replayed 5 times). Builds are
 * interleaved pass by pass (the first pass warms the JIT and is not counted); CPU µs
 * per k_step, min and median. The check sum of the motor outputs must agree: a build
 * that changes a bit is not a candidate, whatever its speed.
 */
import { parseArgs } from 'node:util';
import { readFileSync } from 'node:fs';
import { Kernel } from '../../shared/kernel.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { develop } from '../../shared/develop.ts';
import { buildBrain } from '../../shared/brain.ts';
import { Rng } from '../../shared/rng.ts';
import { DEFAULT_SIM_PARAMS } from '../../shared/params.ts';

const { values, positionals } = parseArgs({ options: { reps: { type: 'string' } }, allowPositionals: true });
if (positionals.length < 1) throw new Error('usage: kernel-builds.ts A.wasm [B.wasm ...] [--reps N]');
const reps = Number(values.reps ?? 8);
const kernels = await Promise.all(positionals.map((f) => Kernel.load(new Uint8Array(readFileSync(f)))));
const specs = Array.from({ length: 24 }, (_, i) => buildBrain(develop(randomGenome(Rng.from(4242, i), kernels[0]).genome, kernels[0])));
const opts = { dt: DEFAULT_SIM_PARAMS.dt, proprioception: true, updatesPerStep: DEFAULT_SIM_PARAMS.brainUpdatesPerStep, accelScale: DEFAULT_SIM_PARAMS.accelScale };
const rng = Rng.from(7, 0);
const inputs = specs.map((s) =>
  Array.from({ length: 200 }, () => {
    const x = Float64Array.from({ length: s.nLimbs * 13 }, () => rng.uniform(-1, 1));
    for (let l = 0; l < s.nLimbs; l++) {
      const o = l * 13 + 3;
      const n = Math.hypot(x[o], x[o + 1], x[o + 2], x[o + 3]);
      for (let k = 0; k < 4; k++) x[o + k] /= n;
    }
    return x;
  }),
);
const times: number[][] = kernels.map(() => []);
const sums: number[] = kernels.map(() => 0);
for (let rep = 0; rep < reps; rep++) {
  kernels.forEach((kernel, k) => {
    const t0 = process.cpuUsage();
    let steps = 0;
    let sum = 0;
    specs.forEach((spec, c) => {
      const ctl = kernel.controller(spec, opts);
      for (let it = 0; it < 5; it++)
        for (const input of inputs[c]) {
          ctl.input.set(input);
          ctl.step();
          for (let l = 0; l < spec.nLimbs; l++) sum += ctl.output[l];
          steps++;
        }
      ctl.dispose();
    });
    const u = process.cpuUsage(t0);
    if (rep > 0) times[k].push((u.user + u.system) / steps);
    sums[k] = sum;
  });
}
const median = (xs: number[]) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
positionals.forEach((f, k) =>
  console.log(`${f}: min ${Math.min(...times[k]).toFixed(3)} µs, median ${median(times[k]).toFixed(3)} µs per step; check ${sums[k]}${sums[k] === sums[0] ? '' : ' (DIFFERS from the first build)'}`),
);
