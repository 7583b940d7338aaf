/**
 * Browser side of tests/browser-determinism.test.ts, bundled by esbuild.
 * Only shared/ code (no server/, no Node APIs): the kernel's bytes are
 * fetched from the test's static server. Values cross the page boundary as
 * bit-exact JSON text (tests/helpers/canonical.ts), so nothing is lost or
 * normalised in transit.
 */
import { type Engine, loadEngine } from '../../shared/engine.ts';
import type { Genome } from '../../shared/genome.ts';
import { type EvaluationParams, type FitnessParams, type RapierBuild, type SimParams, evaluationParams } from '../../shared/params.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { evaluate } from '../../shared/simulate.ts';
import { fromExactJson, toExactJson } from '../helpers/canonical.ts';

export interface ParamsOverrides {
  sim?: Partial<SimParams>;
  fitness?: Partial<FitnessParams>;
  generation?: number;
}

export interface DeterminismApi {
  /** Evaluates each genome (given as bit-exact JSON of Genome[]); returns bit-exact JSON of EvaluationResult[]. */
  runEvaluations(kernelUrl: string, build: RapierBuild, genomesExactJson: string, paramsOverrides: ParamsOverrides): Promise<string>;
  /** Evaluates each {genome, params} (bit-exact JSON, params whole as a run would give them); returns bit-exact JSON of EvaluationResult[]. odeUrl: ODE's module, for jobs of sim.engine 'ode'. */
  runJobs(kernelUrl: string, jobsExactJson: string, odeUrl?: string): Promise<string>;
  /** randomGenome(Rng.from(...keys, i), kernel) for i < count; returns bit-exact JSON of {genome, tries}[]. */
  generateGenomes(kernelUrl: string, keys: number[], count: number): Promise<string>;
  userAgent(): string;
}

declare global {
  interface Window {
    determinism?: DeterminismApi;
    runEvaluations?: DeterminismApi['runEvaluations'];
  }
}

const kernels = new Map<string, Promise<ArrayBuffer>>();
/** A module's bytes, fetched once per URL. */
function kernelBytes(url: string): Promise<ArrayBuffer> {
  let p = kernels.get(url);
  if (!p) {
    p = fetch(url).then((r) => {
      if (!r.ok) throw new Error(`fetch ${url}: HTTP ${r.status}`);
      return r.arrayBuffer();
    });
    kernels.set(url, p);
  }
  return p;
}

async function engineFor(kernelUrl: string, build: RapierBuild, odeUrl?: string): Promise<Engine> {
  // A fresh kernel (and ODE) instance per call; the Rapier module is cached by build.
  return loadEngine(build, await kernelBytes(kernelUrl), odeUrl ? await kernelBytes(odeUrl) : undefined);
}

const api: DeterminismApi = {
  async runEvaluations(kernelUrl, build, genomesExactJson, paramsOverrides) {
    const params = evaluationParams(paramsOverrides);
    if (params.sim.rapierBuild !== build) {
      throw new Error(`params.sim.rapierBuild is ${params.sim.rapierBuild} but build ${build} was asked for`);
    }
    const engine = await engineFor(kernelUrl, build);
    const genomes = fromExactJson<Genome[]>(genomesExactJson);
    return toExactJson(genomes.map((g) => evaluate(engine, g, params)));
  },
  async runJobs(kernelUrl, jobsExactJson, odeUrl) {
    const jobs = fromExactJson<{ genome: Genome; params: EvaluationParams }[]>(jobsExactJson);
    const results = [];
    for (const { genome, params } of jobs) {
      results.push(evaluate(await engineFor(kernelUrl, params.sim.rapierBuild, params.sim.engine === 'ode' ? odeUrl : undefined), genome, params));
    }
    return toExactJson(results);
  },
  async generateGenomes(kernelUrl, keys, count) {
    const engine = await engineFor(kernelUrl, 'compat');
    return toExactJson(Array.from({ length: count }, (_, i) => randomGenome(Rng.from(...keys, i), engine.kernel)));
  },
  userAgent: () => navigator.userAgent,
};

window.determinism = api;
window.runEvaluations = api.runEvaluations;
