/**
 * Response shapes of the genealogy endpoints (server/http/routes/genealogy.ts; the request
 * side is validated there): the client checks every answer against these,
 * and tests/genealogy-api.test.ts checks the server against them.
 *
 *   GET /api/creatures/:id/contributions?generation=K&measure=M
 *   GET /api/creatures/:id/pedigree?depth=D
 *   GET /api/runs/:id/convergence?measure=M
 *
 * Pure zod, no Node or DOM APIs.
 */
import { z } from 'zod';

const int = z.number().int();
const id = int.positive();

export const MEASURES = ['pedigree', 'genetic'] as const;
export const measureSchema = z.enum(MEASURES);

/** Bounds of the pedigree endpoint's `depth` (server/http/routes/genealogy.ts pedigreeQuery). */
export const PEDIGREE_DEPTH_MAX = 50;
export const PEDIGREE_DEPTH_DEFAULT = 4;

/** One ancestor in generation K of the creature, with the share of its 2^(g−K) ancestor slots that it fills. */
export const ancestorContributionSchema = z.object({
  id,
  contribution: z.number().gt(0).lte(1 + 1e-9),
  /** Its score; null when the server could not find it (never for a consistent archive). */
  fitness: z.number().nullable(),
});
export type AncestorContribution = z.infer<typeof ancestorContributionSchema>;

export const contributionsSchema = z.object({
  creature: id,
  runId: id,
  creatureGeneration: int.min(0),
  generation: int.min(0),
  measure: measureSchema,
  /** By contribution descending, then id; the contributions sum to 1. */
  ancestors: z.array(ancestorContributionSchema),
});
export type ContributionsDto = z.infer<typeof contributionsSchema>;

export const graphNodeSchema = z.object({
  id,
  generation: int.min(0),
  fitness: z.number(),
  operator: z.string(),
  elite: z.boolean(),
});
export type GraphNodeDto = z.infer<typeof graphNodeSchema>;

/** child → parent; share ½ for each of two parents, 1 for a single parent (copy, clone, elite). */
export const graphEdgeSchema = z.object({
  child: id,
  parent: id,
  share: z.number().gt(0).lte(1),
});
export type GraphEdgeDto = z.infer<typeof graphEdgeSchema>;

export const pedigreeGraphSchema = z
  .object({
    creature: id,
    runId: id,
    depth: int.min(0).max(PEDIGREE_DEPTH_MAX),
    /** Breadth first from the creature (nodes[0]). */
    nodes: z.array(graphNodeSchema).min(1),
    edges: z.array(graphEdgeSchema),
  })
  .superRefine((g, ctx) => {
    const ids = new Set(g.nodes.map((n) => n.id));
    if (g.nodes[0]?.id !== g.creature) ctx.addIssue({ code: 'custom', path: ['nodes', 0], message: 'the first node must be the creature' });
    g.edges.forEach((e, i) => {
      if (!ids.has(e.child) || !ids.has(e.parent)) ctx.addIssue({ code: 'custom', path: ['edges', i], message: `edge ${e.child}→${e.parent} names a node not in the graph` });
    });
  });
export type PedigreeGraphDto = z.infer<typeof pedigreeGraphSchema>;

export const convergencePointSchema = z.object({
  generation: int.min(1),
  /** The creature measured: the best of its generation. */
  id,
  /** Generation-0 creatures with a positive share. */
  contributors: int.min(1),
  /** Inverse Simpson index 1/Σw² of the generation-0 shares. */
  effective: z.number().gte(1 - 1e-9),
  /** Earliest earlier generation whose measured creature has the identical mix, else null. */
  sameMixAs: int.min(0).nullable(),
  /** Its generation-0 shares, by share descending then id. */
  mix: z.array(z.object({ id, share: z.number().gt(0).lte(1 + 1e-9) })),
});
export type ConvergencePointDto = z.infer<typeof convergencePointSchema>;

export const convergenceSchema = z.object({
  runId: id,
  measure: measureSchema,
  points: z.array(convergencePointSchema),
  identical: z.array(z.object({ generations: z.array(int), ids: z.array(id) })),
  /** Generation-0 ids by total share over the points, descending (series order of a stacked chart). */
  lineages: z.array(id),
});
export type ConvergenceDto = z.infer<typeof convergenceSchema>;
