/** Genealogy: contributions, pedigree graph, convergence, phylogeny export (docs/api.md, "Genealogy"; answers: shared/genealogy-api.ts). */
import { z } from 'zod';
import { queryNumber } from '../../../shared/api.ts';
import { MEASURES, PEDIGREE_DEPTH_DEFAULT, PEDIGREE_DEPTH_MAX } from '../../../shared/genealogy-api.ts';
import { DomainError } from '../../errors.ts';
import type { Endpoint } from '../endpoint.ts';
import { parseQuery } from '../validate.ts';
import { creatureOfPath } from './creatures.ts';
import { runOf } from './runs.ts';

const measure = z.enum(MEASURES).optional();
const contributionsQuery = z.object({ generation: queryNumber(z.number().int().min(0).max(100_000)).optional(), measure }).strict();
const pedigreeQuery = z.object({ depth: queryNumber(z.number().int().min(0).max(PEDIGREE_DEPTH_MAX)).optional() }).strict();
const convergenceQuery = z.object({ measure }).strict();

export const genealogyRoutes: readonly Endpoint[] = [
  {
    method: 'GET',
    path: '/creatures/:id/contributions',
    takesQuery: true,
    handle: (ctx, req, res) => {
      const c = creatureOfPath(ctx, req);
      const q = parseQuery(contributionsQuery, req);
      const k = q.generation ?? 0;
      if (k >= c.generation) {
        const why = c.generation === 0 ? 'a generation-0 creature has no ancestors' : `must be below the creature's generation ${c.generation}`;
        throw new DomainError('invalid', `query.generation: ${why}, got ${k}`, 'query.generation');
      }
      res.json(ctx.genealogy.contributions(c, k, q.measure ?? 'pedigree'));
    },
  },
  {
    method: 'GET',
    path: '/creatures/:id/pedigree',
    takesQuery: true,
    handle: (ctx, req, res) => {
      const c = creatureOfPath(ctx, req);
      const q = parseQuery(pedigreeQuery, req);
      res.json(ctx.genealogy.pedigree(c, q.depth ?? PEDIGREE_DEPTH_DEFAULT));
    },
  },
  {
    method: 'GET',
    path: '/runs/:id/convergence',
    takesQuery: true,
    handle: (ctx, req, res) => {
      const run = runOf(ctx, req);
      res.json(ctx.genealogy.convergence(run.id, parseQuery(convergenceQuery, req).measure ?? 'pedigree'));
    },
  },
  {
    method: 'GET',
    path: '/runs/:id/phylogeny',
    handle: (ctx, req, res) => {
      const run = runOf(ctx, req);
      res.setHeader('Content-Disposition', `attachment; filename="upright-run${run.id}-phylogeny.csv"`);
      res.type('text/csv').send(ctx.genealogy.phylogenyCsv(run.id));
    },
  },
];
