/**
 * Seeded random genomes with the type priors of "a hypothetically ideal
 * phenotype" (MODEL.md §2): gene 0 a TORSO, exactly one HEAD on it (never
 * recursed or reflected), the rest LIMBs, recursion with p = 0.5, reflection
 * with p = 0.95. Only genomes that develop and pass the quality checks are
 * returned.
 */
import {
  type Activation,
  type Connection,
  type Gene,
  type Genome,
  type LimbType,
  GENOME_VERSION,
  JOINT_LIMIT,
  MAX_RECURSION,
  SENSORS_PER_LIMB,
  q4,
} from './genome.ts';
import type { Rng } from './rng.ts';
import type { KernelMath } from './kernel.ts';
import { develop } from './develop.ts';
import { checkQuality } from './quality.ts';

/** Side ranges (m) per type; the torso and limbs are then stretched on x [code: ×6]. */
export interface GenomePriors {
  readonly minGenes: number;
  readonly maxGenes: number;
  readonly sides: Readonly<Record<LimbType, readonly [number, number]>>;
  readonly elongation: number;
  /**
   * Per type, the factor on each side (x along the limb, away from its parent; y; z). Absent:
   * x × elongation for TORSO and LIMB, the HEAD unstretched. The authors' world stretches a
   * torso's length and width and a limb's width (MODEL.md §1b).
   */
  readonly stretch?: Readonly<Record<LimbType, readonly [number, number, number]>>;
  readonly recursionP: number;
  readonly reflectP: number;
  readonly hiddenNeurons: readonly [number, number];
  readonly inputsPerNeuron: readonly [number, number];
  readonly weight: number;
  readonly threshold: number;
  /** Random tries before giving up on one valid genome. */
  readonly maxTries: number;
}

const priors: GenomePriors = {
  minGenes: 4, // [code]
  maxGenes: 5, // [code]
  sides: { HEAD: [0.1, 0.2], TORSO: [0.06, 0.12], LIMB: [0.03, 0.08] }, // [choice]
  elongation: 6, // [code]
  recursionP: 0.5, // [code]
  reflectP: 0.95, // [code]
  hiddenNeurons: [1, 3], // [choice]; at most 9 + the actuator = 10 [code]
  inputsPerNeuron: [1, 4], // [choice]; at most 10 [code]
  weight: 2, // [choice] weights in ±2
  threshold: 0.5, // [code]
  maxTries: 10000,
};
export const DEFAULT_PRIORS: GenomePriors = Object.freeze(priors);

export function randomConnection(rng: Rng, p: GenomePriors): Connection {
  const r = rng.next();
  const from = r < 0.5 ? 0 : r < 0.75 ? 1 : 2 + rng.int(0, 3);
  const signal = rng.int(0, SENSORS_PER_LIMB + 9);
  return [from, signal, q4(rng.uniform(-p.weight, p.weight))];
}

function randomInputs(rng: Rng, p: GenomePriors): Connection[] {
  return Array.from({ length: rng.int(p.inputsPerNeuron[0], p.inputsPerNeuron[1]) }, () => randomConnection(rng, p));
}

export function randomGene(rng: Rng, type: LimbType, parent: number, p: GenomePriors): Gene {
  const [lo, hi] = p.sides[type];
  const side = () => rng.uniform(lo, hi);
  const m = p.stretch?.[type] ?? (type === 'HEAD' ? [1, 1, 1] : [p.elongation, 1, 1]);
  // x·1 is x exactly, so the default priors draw the same bits as before stretch existed
  const size: [number, number, number] = [side() * m[0], side() * m[1], side() * m[2]];
  const limb = type === 'LIMB';
  return {
    type,
    size: [q4(size[0]), q4(size[1]), q4(size[2])],
    parent,
    attach: [q4(rng.uniform(-Math.PI, Math.PI)), q4(rng.uniform(-Math.PI / 2, Math.PI / 2))],
    joint: { axis: q4(rng.uniform(-Math.PI, Math.PI)), min: q4(-JOINT_LIMIT), max: q4(JOINT_LIMIT) },
    recursion: limb && rng.chance(p.recursionP) ? rng.int(1, MAX_RECURSION) : 0,
    reflect: limb && rng.chance(p.reflectP),
    neurons: Array.from({ length: rng.int(p.hiddenNeurons[0], p.hiddenNeurons[1]) }, () => ({
      fn: (rng.chance(0.5) ? 'sigmoid' : 'tanh') as Activation,
      threshold: q4(rng.uniform(-p.threshold, p.threshold)),
      inputs: randomInputs(rng, p),
    })),
    actuator: randomInputs(rng, p),
  };
}

/** One random genome, valid or not. */
export function randomGenomeCandidate(rng: Rng, p: GenomePriors = DEFAULT_PRIORS): Genome {
  const n = rng.int(p.minGenes, p.maxGenes);
  const genes: Gene[] = [randomGene(rng, 'TORSO', -1, p), randomGene(rng, 'HEAD', 0, p)];
  for (let i = 2; i < n; i++) {
    // limbs hang from the torso or from earlier limbs, never from the head
    const parents = genes.map((g, k) => (g.type === 'HEAD' ? -1 : k)).filter((k) => k >= 0);
    genes.push(randomGene(rng, 'LIMB', rng.pick(parents), p));
  }
  return { version: GENOME_VERSION, genes };
}

export function isViable(genome: Genome, m: KernelMath): boolean {
  return checkQuality(genome, develop(genome, m)).length === 0;
}

/** A random genome that develops and passes the quality checks, and how many tries it took. */
export function randomGenome(rng: Rng, m: KernelMath, p: GenomePriors = DEFAULT_PRIORS): { genome: Genome; tries: number } {
  for (let tries = 1; tries <= p.maxTries; tries++) {
    const g = randomGenomeCandidate(rng, p);
    if (isViable(g, m)) return { genome: g, tries };
  }
  throw new Error(`no viable random genome in ${p.maxTries} tries`);
}
