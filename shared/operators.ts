/**
 * Reproduction operators (MODEL.md §6): crossover, picking, mutation,
 * grafting, and the light mutation every child gets. Each returns a new
 * genome (inputs are never changed) and the share of genes that came from
 * parent A, for the genetic contribution measure.
 *
 * Only arithmetic on seeded uniforms: no Math.random, nothing transcendental.
 */
import {
  type Connection,
  type Gene,
  type Genome,
  type LimbType,
  type Neuron,
  JOINT_LIMIT,
  MAX_HIDDEN_NEURONS,
  MAX_INPUTS,
  MAX_RECURSION,
  q4,
} from './genome.ts';
import type { Rng } from './rng.ts';
import type { EvolutionParams } from './evolution.ts';
import { EVOLUTION_PARAMS, defaultsOf } from './run-params.ts';
import { type GenomePriors, DEFAULT_PRIORS, randomConnection, randomGene } from './random-genome.ts';

export const OPERATORS = ['crossover', 'picking', 'mutate-a', 'mutate-b', 'grafting'] as const;
export type Operator = (typeof OPERATORS)[number];

/** Mutation's rates and steps (shared/run-params.ts, `mutation.*`). */
export type MutationParams = Readonly<EvolutionParams['mutation']>;

/** Bounds (m) on a box's sides: one range for all three, or one per side (x, y, z). */
export type SideRange = [number, number];
export type SizeLimit = SideRange | [SideRange, SideRange, SideRange];

/** The range side k of a box may take. */
export function sideLimit(limit: SizeLimit, k: number): SideRange {
  return typeof limit[0] === 'number' ? (limit as SideRange) : (limit as SideRange[])[k];
}

/** Legacy bounds, kept so that runs stored without `sizeLimits` resume identically. */
const LEGACY_SIZE_LIMITS: Readonly<Record<LimbType, SizeLimit>> = Object.freeze({
  HEAD: [0.01, 3],
  TORSO: [0.01, 3],
  LIMB: [0.01, 3],
});

/**
 * The same limits as random initialisation ([choice], MODEL.md §2 is silent): the
 * smallest side a random gene of the type can have up to the largest (its
 * elongated axis), so evolution reshapes limbs but cannot grow them past the
 * "hypothetically ideal phenotype" the priors describe.
 */
export function sizeLimitsFromPriors(p: GenomePriors): Record<LimbType, SizeLimit> {
  const lim = (t: LimbType, stretch: number): [number, number] => [p.sides[t][0], q4(p.sides[t][1] * stretch)];
  const { stretch } = p;
  if (stretch) {
    // per side, so a limb's thin sides cannot grow to its stretched one (no 7 m poles)
    const per = (t: LimbType) => stretch[t].map((m) => lim(t, m)) as unknown as SizeLimit;
    return { HEAD: per('HEAD'), TORSO: per('TORSO'), LIMB: per('LIMB') };
  }
  return { HEAD: lim('HEAD', 1), TORSO: lim('TORSO', p.elongation), LIMB: lim('LIMB', p.elongation) };
}

export const DEFAULT_MUTATION: MutationParams = Object.freeze({
  ...(defaultsOf(EVOLUTION_PARAMS.fields.mutation) as Omit<MutationParams, 'sizeLimits'>),
  sizeLimits: sizeLimitsFromPriors(DEFAULT_PRIORS),
});

export interface Offspring {
  readonly genome: Genome;
  /** Share of the child's genes taken from parent A. */
  readonly shareA: number;
}

type MGene = {
  -readonly [K in keyof Gene]: Gene[K] extends readonly (infer T)[] ? T[] : Gene[K] extends object ? { -readonly [J in keyof Gene[K]]: Gene[K][J] } : Gene[K];
};

const cloneGene = (g: Gene): Gene => JSON.parse(JSON.stringify(g)) as Gene;
const withGenes = (g: Genome, genes: Gene[]): Genome => ({ version: g.version, genes });
const clamp = (x: number, lo: number, hi: number) => Math.min(hi, Math.max(lo, x));
/** Roughly normal in [−1, 1]-ish: mean of three uniforms, scaled (Irwin–Hall), arithmetic only. */
const bell = (rng: Rng) => (rng.next() + rng.next() + rng.next() - 1.5) * (2 / 1.5);
const wrapAngle = (a: number) => (a > Math.PI ? a - 2 * Math.PI : a < -Math.PI ? a + 2 * Math.PI : a);

/** Copy A, then a contiguous run of genes from B at the same positions. */
export function crossover(a: Genome, b: Genome, rng: Rng): Offspring {
  const n = Math.min(a.genes.length, b.genes.length);
  const start = rng.int(0, n - 1);
  const len = rng.int(1, n - start);
  const genes = a.genes.map((g, i) => cloneGene(i >= start && i < start + len ? b.genes[i] : g));
  return { genome: withGenes(a, genes), shareA: (a.genes.length - len) / a.genes.length };
}

/** Copy A, then single genes from B at the same positions. */
export function picking(a: Genome, b: Genome, rng: Rng): Offspring {
  const n = Math.min(a.genes.length, b.genes.length);
  const genes = a.genes.map(cloneGene);
  const taken = new Set<number>();
  const count = rng.int(1, Math.max(1, Math.floor(n / 2)));
  for (let k = 0; k < count; k++) taken.add(rng.int(0, n - 1));
  for (const i of taken) genes[i] = cloneGene(b.genes[i]);
  return { genome: withGenes(a, genes), shareA: (a.genes.length - taken.size) / a.genes.length };
}

/** Copy A, then attach a subtree of B's genes at one of A's non-head genes, as far as the genome size allows. */
export function grafting(a: Genome, b: Genome, rng: Rng, priors: GenomePriors = DEFAULT_PRIORS): Offspring {
  const genes = a.genes.map(cloneGene);
  const room = priors.maxGenes - genes.length;
  const roots = b.genes.map((g, i) => (i > 0 && g.type !== 'HEAD' ? i : -1)).filter((i) => i > 0);
  if (room <= 0 || roots.length === 0) return { genome: withGenes(a, genes), shareA: 1 };
  const root = rng.pick(roots);
  // B's subtree under root, in genome order (parents come first)
  const inTree = new Set<number>([root]);
  b.genes.forEach((g, i) => {
    if (i > root && inTree.has(g.parent)) inTree.add(i);
  });
  const subtree = [...inTree].sort((x, y) => x - y).slice(0, room);
  const hosts = genes.map((g, i) => (g.type === 'HEAD' ? -1 : i)).filter((i) => i >= 0);
  const host = rng.pick(hosts);
  const newIndex = new Map<number, number>();
  for (const i of subtree) {
    const g = b.genes[i];
    const parent = i === root ? host : newIndex.get(g.parent);
    if (parent === undefined) continue; // its parent did not fit
    newIndex.set(i, genes.length);
    genes.push({ ...cloneGene(g), parent });
  }
  return { genome: withGenes(a, genes), shareA: a.genes.length / genes.length };
}

function perturbConnections(list: readonly Connection[], rng: Rng, p: MutationParams, s: number, priors: GenomePriors): Connection[] {
  const out: Connection[] = list.map((c) =>
    rng.chance(p.fieldRate) ? [c[0], c[1], q4(clamp(c[2] + bell(rng) * p.weightStep * s, -10, 10))] : [c[0], c[1], c[2]],
  );
  if (rng.chance(p.fieldRate * s) && out.length < MAX_INPUTS) out.push(randomConnection(rng, priors));
  if (rng.chance(p.fieldRate * s) && out.length > 0) out.splice(rng.int(0, out.length - 1), 1);
  if (rng.chance(p.fieldRate * s) && out.length > 0) {
    // rewire one input to another source
    const k = rng.int(0, out.length - 1);
    const fresh = randomConnection(rng, priors);
    out[k] = [fresh[0], fresh[1], out[k][2]];
  }
  return out;
}

function mutateGene(src: Gene, index: number, rng: Rng, p: MutationParams, s: number, priors: GenomePriors): Gene {
  const g = cloneGene(src) as unknown as MGene;
  const f = () => rng.chance(p.fieldRate);
  if (f()) {
    const limit = (p.sizeLimits ?? LEGACY_SIZE_LIMITS)[g.type];
    g.size = g.size.map((x, k) => {
      const [lo, hi] = sideLimit(limit, k);
      return q4(clamp(x * (1 + bell(rng) * p.sizeStep * s), lo, hi));
    }) as MGene['size'];
  }
  if (f()) g.attach = [q4(wrapAngle(g.attach[0] + bell(rng) * p.angleStep * s)), q4(clamp(g.attach[1] + bell(rng) * p.angleStep * s, -Math.PI / 2, Math.PI / 2))];
  if (f()) g.joint.axis = q4(wrapAngle(g.joint.axis + bell(rng) * p.angleStep * s));
  if (f()) {
    const lo = q4(clamp(g.joint.min + bell(rng) * p.angleStep * s, -JOINT_LIMIT, 0));
    const hi = q4(clamp(g.joint.max + bell(rng) * p.angleStep * s, 0, JOINT_LIMIT));
    g.joint = { ...g.joint, min: lo, max: hi };
  }
  // the root and the head stay single: never recursed or reflected
  if (index > 0 && g.type === 'LIMB') {
    if (f()) g.recursion = clamp(g.recursion + (rng.chance(0.5) ? 1 : -1), 0, MAX_RECURSION);
    if (rng.chance(p.fieldRate * 0.2)) g.reflect = !g.reflect;
  }
  g.neurons = g.neurons.map((n) => {
    const m: { -readonly [K in keyof Neuron]: Neuron[K] } = { ...n, inputs: [...n.inputs] };
    if (f()) m.threshold = q4(clamp(m.threshold + bell(rng) * p.weightStep * s * 0.5, -0.5, 0.5));
    if (rng.chance(p.fieldRate * 0.2)) m.fn = m.fn === 'tanh' ? 'sigmoid' : 'tanh';
    m.inputs = perturbConnections(m.inputs, rng, p, s, priors);
    return m;
  });
  if (rng.chance(p.fieldRate * 0.2 * s) && g.neurons.length < MAX_HIDDEN_NEURONS) {
    g.neurons.push({ fn: rng.chance(0.5) ? 'tanh' : 'sigmoid', threshold: q4(rng.uniform(-0.5, 0.5)), inputs: [randomConnection(rng, priors)] });
  }
  if (rng.chance(p.fieldRate * 0.2 * s) && g.neurons.length > 0) g.neurons.splice(rng.int(0, g.neurons.length - 1), 1);
  g.actuator = perturbConnections(g.actuator, rng, p, s, priors);
  return g as unknown as Gene;
}

/** Removes gene k: its children hang from k's parent, later indices shift down. */
function removeGene(genes: Gene[], k: number): Gene[] {
  const up = genes[k].parent;
  return genes
    .filter((_, i) => i !== k)
    .map((g) => {
      const parent = g.parent === k ? up : g.parent > k ? g.parent - 1 : g.parent;
      return parent === g.parent ? g : { ...g, parent };
    });
}

/** Perturbs sizes, attachment, joint, recursion, reflection, neurons and connections; may add or remove a gene. */
export function mutate(a: Genome, rng: Rng, p: MutationParams = DEFAULT_MUTATION, priors: GenomePriors = DEFAULT_PRIORS): Genome {
  let genes = a.genes.map((g, i) => (rng.chance(p.geneRate) ? mutateGene(g, i, rng, p, 1, priors) : cloneGene(g)));
  if (rng.chance(p.geneCountRate)) {
    const removable = genes.map((g, i) => (i > 0 && g.type === 'LIMB' ? i : -1)).filter((i) => i > 0);
    if (rng.chance(0.5) && genes.length < priors.maxGenes) {
      const hosts = genes.map((g, i) => (g.type === 'HEAD' ? -1 : i)).filter((i) => i >= 0);
      genes.push(randomGene(rng, 'LIMB', rng.pick(hosts), priors));
    } else if (genes.length > priors.minGenes && removable.length > 0) {
      genes = removeGene(genes, rng.pick(removable));
    }
  }
  return withGenes(a, genes);
}

/** The light mutation every child gets [code]: one gene, small steps. */
export function lightMutation(a: Genome, rng: Rng, p: MutationParams = DEFAULT_MUTATION, priors: GenomePriors = DEFAULT_PRIORS): Genome {
  const k = rng.int(0, a.genes.length - 1);
  const light = { ...p, fieldRate: 0.3 };
  return withGenes(
    a,
    a.genes.map((g, i) => (i === k ? mutateGene(g, i, rng, light, p.lightScale, priors) : cloneGene(g))),
  );
}

/** Applies one operator to parents A and B. */
export function applyOperator(op: Operator, a: Genome, b: Genome, rng: Rng, p: MutationParams, priors: GenomePriors): Offspring {
  switch (op) {
    case 'crossover':
      return crossover(a, b, rng);
    case 'picking':
      return picking(a, b, rng);
    case 'mutate-a':
      return { genome: mutate(a, rng, p, priors), shareA: 1 };
    case 'mutate-b':
      return { genome: mutate(b, rng, p, priors), shareA: 0 };
    case 'grafting':
      return grafting(a, b, rng, priors);
  }
}
