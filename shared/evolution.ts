/**
 * The genetic algorithm's parameters, presets and pure breeding steps
 * (MODEL.md §6). Everything random about creature (generation, index) comes
 * from Rng.from(seed, generation, index), so a run depends only on its seed
 * and parameters, never on worker count or timing.
 */
import { z } from 'zod';
import type { Genome } from './genome.ts';
import { type EvaluationParams, DEFAULT_FITNESS_PARAMS, DEFAULT_SIM_PARAMS, fitnessParamsIssue } from './params.ts';
import { EVOLUTION_PARAMS, type Fields, type Node, defaultsOf, schemaOf } from './run-params.ts';
import { Rng } from './rng.ts';
import type { KernelMath } from './kernel.ts';
import { type GenomePriors, randomGenome } from './random-genome.ts';
import { WORLDS, type WorldName, worldPriors } from './worlds.ts';
import { DEFAULT_MUTATION, OPERATORS, type Operator, applyOperator, lightMutation, sizeLimitsFromPriors } from './operators.ts';
import { Sampler } from './selection.ts';
import { develop } from './develop.ts';
import { checkQuality } from './quality.ts';

/**
 * A run's parameters (shared/run-params.ts), and the rules across them: the
 * elite must leave room for bred children, some operator must breed, and the
 * fitness's own (fitnessParamsIssue).
 */
export const evolutionParamsSchema = schemaOf(EVOLUTION_PARAMS).superRefine((p, ctx) => {
  if (p.elite >= p.population) ctx.addIssue({ code: 'custom', path: ['elite'], message: 'elite must be smaller than population' });
  const w = Object.values(p.operators).reduce((a, b) => a + b, 0);
  if (!(w > 0)) ctx.addIssue({ code: 'custom', path: ['operators'], message: 'at least one operator needs a positive weight' });
  const issue = fitnessParamsIssue(p.fitness);
  if (issue) ctx.addIssue({ code: 'custom', path: ['fitness', issue.field], message: issue.message });
});
export type EvolutionParams = z.infer<typeof evolutionParamsSchema>;

export const DEFAULT_EVOLUTION: EvolutionParams = Object.freeze({
  ...defaultsOf(EVOLUTION_PARAMS),
  mutation: { ...DEFAULT_MUTATION },
  sim: { ...DEFAULT_SIM_PARAMS },
  fitness: { ...DEFAULT_FITNESS_PARAMS },
}) as EvolutionParams;

export const PRESET_NAMES = ['paper-a', 'paper-b', 'paper-plain', 'upright', 'paper-b-feet', 'paper-b-two-feet', 'paper-b-feet-upright', 'paper-b-head-on-top', 'paper-b-capped', 'paper-b-capped-two-feet', 'paper-b-ends-on-feet', 'paper-b-two-feet-start', 'paper-b-one-foot', 'paper-b-alternate', 'paper-b-feet-only', 'paper-b-feet-time', 'quick'] as const;
export type PresetName = (typeof PRESET_NAMES)[number];

/** paper-b's population, elite and generations, which every preset built on it keeps. */
const PAPER_B_SIZE = { population: 1000, elite: 25, generations: 10 } as const;

/**
 * The paper's experiments (MODEL.md §9). Scores are in our units, which are
 * not the paper's, so the generation-0 thresholds keep the paper's
 * acceptance rates instead of its numbers: paper-a accepted 95 of 55.1k
 * (0.17%), paper-b 1000 of 5.1k (19.6%). Over 2000 random creatures
 * (tests/bench/screening.ts, seed 2025) the 99.83rd percentile of the
 * generation-0 score is 2.43 and the 80th is 0.050.
 */
export const PRESETS: Record<
  PresetName,
  {
    description: string;
    overrides: Partial<EvolutionParams>;
    /** f_min in the authors' world, where scores are in the paper's units: the paper's own for its presets. */
    printedMinScore?: number | null;
  }
> = {
  'paper-a': {
    description: 'The galloper: 95 creatures, elite 25, generations 0–100, generation 0 screened for high scores (paper: 55.1k tries)',
    overrides: { population: 95, elite: 25, generations: 100, minScore: 2.4 },
    printedMinScore: 10,
  },
  'paper-b': {
    description: 'The crawl-stepper: 1000 creatures, elite 25, generations 0–10, generation 0 screened (paper: 5.1k tries)',
    overrides: { ...PAPER_B_SIZE, minScore: 0.05 },
    printedMinScore: 0.5,
  },
  'paper-plain': {
    description: 'Section IV-A1: 1000 creatures, elite 25, generations 0–20, no screening',
    overrides: { population: 1000, elite: 25, generations: 20, minScore: null },
  },
  upright: {
    description:
      'paper-b where a creature that falls and stays down scores 0 (our extension: under the paper\'s fitness alone, leaning over and toppling wins)',
    // minScore keeps paper-b's acceptance rate: the 80th percentile of 1200 random
    // creatures under this rule is 0.0035 (tests/bench/screening.ts --must-end-upright)
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 0.0035,
      fitness: { ...DEFAULT_FITNESS_PARAMS, mustEndUpright: true },
    },
  },
  // Issue 13, item 7 (docs/RESULTS.md, "The smallest change that yields a biped"): paper-b with one
  // rule each, for the authors' world. f_min keeps paper-b's acceptance rate under the rule, 500
  // random creatures of seed 3 (tests/bench/acceptance.ts): 28.4% in the authors' world (paper-b's
  // 0.5 accepts that many there), 20% in the metric world (its 0.05).
  'paper-b-feet': {
    description: "paper-b where a step counts only while neither torso nor head touches the ground (our extension, for --world authors: paper-b's best crawl on their torsos there)",
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 0.047,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'limbs' },
    },
    printedMinScore: 0.35,
  },
  'paper-b-two-feet': {
    description: 'paper-b-feet where a step also counts only on at most two limbs (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 0.028,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'two-limbs' },
    },
    printedMinScore: 0.22,
  },
  // Decided after paper-b-feet's census (docs/RESULTS.md): its best stand on two limb plates and topple.
  'paper-b-feet-upright': {
    description: 'paper-b-feet where a creature that falls and stays down scores 0, as in upright (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      // metric world: under these rules fewer than 20% of random creatures score at all; accept any that does
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'limbs', mustEndUpright: true },
    },
    printedMinScore: 0.052,
  },
  // Decided after paper-b-feet-upright's census (docs/RESULTS.md): its best jump with a limb above the head.
  'paper-b-head-on-top': {
    description: 'paper-b-feet-upright where a step counts only while the head is the highest box (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'limbs', mustEndUpright: true, headOnTop: true },
    },
    // authors' world too: only 18.4% of random creatures score at all (seed 3, 500), fewer than paper-b's 28.4%
    printedMinScore: 1e-6,
  },
  // Decided after paper-b-head-on-top's census (docs/RESULTS.md): its best stand up from lying to 5.7·z0.
  'paper-b-capped': {
    description: 'paper-b-head-on-top where the area weighs a step by min(z, z0): standing up taller than at the start earns nothing (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'limbs', mustEndUpright: true, headOnTop: true, capHeight: true },
    },
    // the cap changes how much a creature scores, not whether: 18.6% of random creatures score (seed 3, 500)
    printedMinScore: 1e-6,
  },
  // Decided after paper-b-capped's census (docs/RESULTS.md): its best walk with the head on top, on three to five limbs.
  'paper-b-capped-two-feet': {
    description: 'paper-b-capped where a step counts only on at most two limbs, as in paper-b-two-feet (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'two-limbs', mustEndUpright: true, headOnTop: true, capHeight: true },
    },
    printedMinScore: 1e-6,
  },
  // Decided after change 7's census (docs/RESULTS.md): its best stand on one or two limbs, then rest their torso on the ground.
  'paper-b-ends-on-feet': {
    description: 'paper-b-capped-two-feet where a creature whose torso or head is on the ground at the end scores 0 (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'two-limbs', mustEndUpright: true, headOnTop: true, capHeight: true, mustEndOnFeet: true },
    },
    printedMinScore: 1e-6,
  },
  // Decided after the census of changes 8 and 9 (docs/RESULTS.md): they walk on two legs that touch down with different boxes.
  'paper-b-two-feet-start': {
    description: 'paper-b-ends-on-feet where a step counts only while the ground is touched by the feet alone: the two LIMB boxes lowest at the start (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'start-feet', mustEndUpright: true, headOnTop: true, capHeight: true, mustEndOnFeet: true },
    },
    printedMinScore: 1e-6,
  },
  // Decided after change 12's census (docs/RESULTS.md): its bipeds keep both feet down and turn the upper body.
  'paper-b-one-foot': {
    description: 'paper-b-two-feet-start where a step counts only while one foot alone touches the ground: double support and flight do not count (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'one-foot', mustEndUpright: true, headOnTop: true, capHeight: true, mustEndOnFeet: true },
    },
    printedMinScore: 1e-6,
  },
  // Decided after change 14's census (docs/RESULTS.md): its best vault over one foot.
  'paper-b-alternate': {
    description: 'paper-b-one-foot where the area is twice the lesser of the two feet\'s areas, so both feet must carry the walk (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'alternate', mustEndUpright: true, headOnTop: true, capHeight: true, mustEndOnFeet: true },
    },
    printedMinScore: 1e-6,
  },
  // Built after change 16's first half (docs/RESULTS.md): its bests step on each foot alone in turn and rest on other limbs between.
  'paper-b-feet-only': {
    description: 'paper-b-alternate where the evaluation ends the moment any box but the two feet touches the ground (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'alternate', mustEndUpright: true, headOnTop: true, capHeight: true, mustEndOnFeet: true, endsOffFeet: true },
    },
    printedMinScore: 1e-6,
  },
  // Built for change 19 (docs/RESULTS.md): change 17's and 18's bests keep to their feet, then leave them within a body length at no cost.
  'paper-b-feet-time': {
    description: 'paper-b-feet-only where a creature that leaves its feet keeps only the share of its scheduled time that came before (our extension, for --world authors)',
    overrides: {
      ...PAPER_B_SIZE,
      minScore: 1e-6,
      fitness: { ...DEFAULT_FITNESS_PARAMS, footing: 'alternate', mustEndUpright: true, headOnTop: true, capHeight: true, mustEndOnFeet: true, endsOffFeet: true, timeOnFeet: true },
    },
    printedMinScore: 1e-6,
  },
  quick: {
    description: 'A small smoke run: 12 creatures, elite 2, generations 0–3, evaluations of 2 s growing 0.5 s a generation (3.5 s at generation 3)',
    overrides: {
      population: 12,
      elite: 2,
      generations: 3,
      minScore: null,
      fitness: { ...DEFAULT_FITNESS_PARAMS, baseSeconds: 2, perGenerationSeconds: 0.5 },
    },
  },
};

/**
 * A preset's parameters in a world (default: metric, as every preset was before worlds). In the
 * authors' world a paper preset takes the paper's printed f_min, since scores there are meant to
 * be in the paper's units; the world's physics and scoring rules are written into `sim` and
 * `fitness`, its size limits into `mutation`.
 */
export function presetParams(name: PresetName, overrides: Partial<EvolutionParams> = {}, world: WorldName = 'metric'): EvolutionParams {
  const preset = PRESETS[name];
  const w = WORLDS[world];
  const base = { ...DEFAULT_EVOLUTION, ...preset.overrides };
  const inWorld: Partial<EvolutionParams> =
    world === 'metric'
      ? {}
      : {
          world,
          ...(preset.printedMinScore !== undefined ? { minScore: preset.printedMinScore } : {}),
          mutation: { ...base.mutation, sizeLimits: sizeLimitsFromPriors(w.priors) },
        };
  return evolutionParamsSchema.parse({
    ...base,
    ...inWorld,
    ...overrides,
    sim: { ...base.sim, ...w.sim, ...overrides.sim },
    fitness: { ...base.fitness, ...w.fitness, ...overrides.fitness },
  });
}

/**
 * `path=value` settings (the CLI's `evolve --set`) override any run parameter by its dotted path
 * (`fitness.variant=authors-code`, `minScore=0.2`, `sim.maxMotorForce=1000`);
 * the value is read as JSON when it parses, else as a string, and the whole
 * parameter set is validated again.
 */
export function applySettings(params: EvolutionParams, settings: readonly string[]): EvolutionParams {
  const out = structuredClone(params) as unknown as Record<string, unknown>;
  for (const s of settings) {
    const eq = s.indexOf('=');
    if (eq <= 0) throw new Error(`--set wants path=value, got ${JSON.stringify(s)}`);
    const path = s.slice(0, eq).split('.');
    const raw = s.slice(eq + 1);
    let value: unknown;
    try {
      value = JSON.parse(raw);
    } catch {
      value = raw;
    }
    let node = out;
    let fields: Fields | undefined = EVOLUTION_PARAMS.fields;
    for (const [i, key] of path.entries()) {
      // a parameter of the table may be set even when the run leaves it out (an optional one)
      const known = Object.hasOwn(node, key) || (fields !== undefined && Object.hasOwn(fields, key));
      if (!known) throw new Error(`--set ${path.join('.')}: no parameter ${JSON.stringify(path.slice(0, i + 1).join('.'))}`);
      if (i === path.length - 1) node[key] = value;
      else {
        if (node[key] === undefined || node[key] === null) node[key] = {};
        node = node[key] as Record<string, unknown>;
        const n: Node | undefined = fields?.[key];
        fields = n?.kind === 'group' ? n.fields : undefined;
      }
    }
  }
  return evolutionParamsSchema.parse(out);
}

export function evaluationParamsFor(p: EvolutionParams, generation: number): EvaluationParams {
  return { sim: p.sim, fitness: p.fitness, generation };
}

/** The genome priors of a run's world. */
export function priorsFor(p: Pick<EvolutionParams, 'world'>): GenomePriors {
  return worldPriors(p.world ?? 'metric');
}

/** Generation-0 candidate number `tryIndex`: a random viable genome from its own stream. */
export function randomCandidate(seed: number, tryIndex: number, m: KernelMath, priors: GenomePriors = worldPriors('metric')): Genome {
  return randomGenome(Rng.from(seed, 0, tryIndex), m, priors).genome;
}

export interface ParentRef {
  readonly id: number;
  readonly genome: Genome;
}

export interface Child {
  readonly genome: Genome;
  readonly parentA: number | null;
  readonly parentB: number | null;
  readonly operator: Operator | 'elite' | 'clone' | 'random';
  readonly elite: boolean;
  readonly shareA: number | null;
  /** Children bred before one passed the quality checks. */
  readonly tries: number;
}

function drawOperator(p: EvolutionParams, rng: Rng): Operator {
  const total = OPERATORS.reduce((s, o) => s + p.operators[o], 0);
  let u = rng.next() * total;
  for (const o of OPERATORS) {
    u -= p.operators[o];
    if (u < 0 && p.operators[o] > 0) return o;
  }
  return OPERATORS.filter((o) => p.operators[o] > 0).at(-1)!;
}

const MAX_PARENT_PAIRS = 20;

/**
 * The child at `index` of generation g ≥ 1, bred from the previous generation.
 * Indices below the elite count are the elites, copied unchanged.
 */
export function breed(
  p: EvolutionParams,
  seed: number,
  generation: number,
  index: number,
  parents: readonly ParentRef[],
  sampler: Sampler,
  elites: readonly number[],
  m: KernelMath,
): Child {
  if (index < elites.length) {
    const e = parents[elites[index]];
    return { genome: e.genome, parentA: e.id, parentB: e.id, operator: 'elite', elite: true, shareA: 1, tries: 1 };
  }
  const rng = Rng.from(seed, generation, index);
  const priors = priorsFor(p);
  let tries = 0;
  for (let pair = 0; pair < MAX_PARENT_PAIRS; pair++) {
    const a = parents[sampler.draw(rng)];
    const b = parents[sampler.draw(rng)];
    for (let t = 0; t < p.qualityRetries; t++) {
      tries++;
      const op = drawOperator(p, rng);
      const off = applyOperator(op, a.genome, b.genome, rng, p.mutation, priors);
      const genome = lightMutation(off.genome, rng, p.mutation, priors);
      if (checkQuality(genome, develop(genome, m)).length > 0) continue;
      // a mutation copy has one parent, recorded twice
      if (op === 'mutate-a') return { genome, parentA: a.id, parentB: a.id, operator: op, elite: false, shareA: 1, tries };
      if (op === 'mutate-b') return { genome, parentA: b.id, parentB: b.id, operator: op, elite: false, shareA: 1, tries };
      return { genome, parentA: a.id, parentB: b.id, operator: op, elite: false, shareA: off.shareA, tries };
    }
  }
  // Nothing viable after every retry: an unchanged copy of a parent (always viable) keeps the index filled.
  const a = parents[sampler.draw(rng)];
  return { genome: a.genome, parentA: a.id, parentB: a.id, operator: 'clone', elite: false, shareA: 1, tries };
}
