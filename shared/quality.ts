/**
 * Quality checks run before any simulation (MODEL.md §2): a body that fails
 * one is never simulated, and the reason says which check failed.
 */
import type { Genome } from './genome.ts';
import { type Phenotype, MAX_LIMBS, limbBox } from './develop.ts';
import { boxPenetration } from './geometry.ts';

export const QUALITY_REASONS = [
  'root-not-torso',
  'no-head',
  'two-heads',
  'too-many-limbs',
  'degenerate-size',
  'interpenetrating',
] as const;
export type QualityReason = (typeof QUALITY_REASONS)[number];

export interface QualityProblem {
  readonly reason: QualityReason;
  readonly message: string;
}

export interface QualityOptions {
  /** Box sides outside [minSize, maxSize] metres are degenerate. */
  readonly minSize: number;
  readonly maxSize: number;
  /** Overlap deeper than this (m) between limbs not jointed together counts as interpenetration. */
  readonly overlapTolerance: number;
}

// maxSize 8 m admits the authors' world (sides up to 1.2 m × 6); the metric world's priors and
// mutation limits never exceed 3 m, so no metric genome changes verdict.
export const DEFAULT_QUALITY: QualityOptions = Object.freeze({ minSize: 0.01, maxSize: 8, overlapTolerance: 1e-3 });

/** All the checks a body fails (empty when it may be simulated). */
export function checkQuality(genome: Genome, body: Phenotype, opts: QualityOptions = DEFAULT_QUALITY): QualityProblem[] {
  const problems: QualityProblem[] = [];
  if (genome.genes[0].type !== 'TORSO') {
    problems.push({ reason: 'root-not-torso', message: `gene 0 must be a TORSO, got ${genome.genes[0].type}` });
  }
  genome.genes.forEach((g, i) => {
    const bad = g.size.find((s) => !Number.isFinite(s) || s < opts.minSize || s > opts.maxSize);
    if (bad !== undefined) {
      problems.push({
        reason: 'degenerate-size',
        message: `gene ${i} has a side of ${bad} m (allowed ${opts.minSize}..${opts.maxSize})`,
      });
    }
  });
  if (body.truncated || body.limbs.length > MAX_LIMBS) {
    problems.push({ reason: 'too-many-limbs', message: `the body develops more than ${MAX_LIMBS} limbs` });
  }
  const heads = body.limbs.filter((l) => l.type === 'HEAD').length;
  if (heads === 0) problems.push({ reason: 'no-head', message: 'the body has no HEAD limb' });
  if (heads > 1) problems.push({ reason: 'two-heads', message: `the body has ${heads} HEAD limbs (exactly one is allowed)` });

  if (problems.length === 0) {
    const limbs = body.limbs;
    const boxes = limbs.map(limbBox);
    search: for (let i = 0; i < limbs.length; i++) {
      for (let j = i + 1; j < limbs.length; j++) {
        if (limbs[j].parent === i || limbs[i].parent === j) continue; // jointed: they meet at the joint
        const depth = boxPenetration(boxes[i], boxes[j]);
        if (depth > opts.overlapTolerance) {
          problems.push({
            reason: 'interpenetrating',
            message: `limbs ${i} and ${j} overlap by ${depth.toFixed(4)} m in the initial pose`,
          });
          break search;
        }
      }
    }
  }
  return problems;
}
