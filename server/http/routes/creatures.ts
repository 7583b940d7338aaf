/** Creatures: one with its genome and replay parameters, its gait class, its genome as a download (docs/api.md, "Creatures"). */
import type { Request } from 'express';
import type { CreatureRecord } from '../../archive.ts';
import { creatureOf, creatureView, gaitOf } from '../../creatures.ts';
import type { ApiContext, Endpoint } from '../endpoint.ts';
import { idParam } from '../validate.ts';

/** The creature named by the path's :id (400 for a malformed id, 404 for none). */
export const creatureOfPath = (ctx: ApiContext, req: Request): CreatureRecord => creatureOf(ctx.archive, idParam(req, 'id'));

export const creatureRoutes: readonly Endpoint[] = [
  {
    method: 'GET',
    path: '/creatures/:id',
    handle: (ctx, req, res) => {
      res.json(creatureView(ctx.archive, creatureOfPath(ctx, req)));
    },
  },
  {
    method: 'GET',
    path: '/creatures/:id/gait',
    handle: async (ctx, req, res) => {
      res.json(await gaitOf(ctx.archive, ctx.gaits, creatureOfPath(ctx, req)));
    },
  },
  {
    method: 'GET',
    path: '/creatures/:id/genome',
    handle: (ctx, req, res) => {
      const c = creatureOfPath(ctx, req);
      res.setHeader('Content-Disposition', `attachment; filename="upright-run${c.runId}-creature${c.id}.json"`);
      res.type('application/json').send(JSON.stringify(c.genome, null, 1) + '\n');
    },
  },
];
