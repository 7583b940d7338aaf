/** Runs: list, create, read, pause / resume / stop, extend, and their per-generation statistics and creatures (docs/api.md, "Runs"). */
import type { Request } from 'express';
import type { RunRecord } from '../../archive.ts';
import { creatureSummaries } from '../../creatures.ts';
import { createRunSchema, creatureQuerySchema, extendRunSchema } from '../../../shared/api.ts';
import type { ApiContext, Endpoint } from '../endpoint.ts';
import { idParam, parseBody, parseQuery } from '../validate.ts';

/** The run named by the path's :id (400 for a malformed id, 404 for none). */
export const runOf = (ctx: ApiContext, req: Request): RunRecord => ctx.manager.get(idParam(req, 'id'));

const action = (name: 'pause' | 'resume' | 'stop'): Endpoint => ({
  method: 'POST',
  path: `/runs/:id/${name}`,
  body: 'none',
  handle: async (ctx, req, res) => {
    const run = runOf(ctx, req);
    res.json(ctx.manager.view(await ctx.manager[name](run.id)));
  },
});

export const runRoutes: readonly Endpoint[] = [
  {
    method: 'GET',
    path: '/runs',
    handle: (ctx, _req, res) => {
      res.json(ctx.archive.listRuns().map((r) => ctx.manager.view(r)));
    },
  },
  {
    method: 'POST',
    path: '/runs',
    body: 'json',
    handle: (ctx, req, res) => {
      const created = ctx.manager.create(parseBody(createRunSchema, req));
      res.status(201).location(`/api/runs/${created.id}`).json(ctx.manager.view(created));
    },
  },
  {
    method: 'GET',
    path: '/runs/:id',
    handle: (ctx, req, res) => {
      res.json(ctx.manager.view(runOf(ctx, req)));
    },
  },
  action('pause'),
  action('resume'),
  action('stop'),
  {
    method: 'POST',
    path: '/runs/:id/extend',
    body: 'json',
    handle: (ctx, req, res) => {
      const run = runOf(ctx, req);
      const { generations } = parseBody(extendRunSchema, req);
      res.json(ctx.manager.view(ctx.manager.extend(run.id, generations)));
    },
  },
  {
    method: 'GET',
    path: '/runs/:id/generations',
    handle: (ctx, req, res) => {
      const run = runOf(ctx, req);
      res.json(ctx.archive.generationStats(run.id).map(({ runId: _r, updatedAt: _u, ...s }) => s));
    },
  },
  {
    method: 'GET',
    path: '/runs/:id/creatures',
    takesQuery: true,
    handle: (ctx, req, res) => {
      const run = runOf(ctx, req);
      res.json(creatureSummaries(ctx.archive, run.id, parseQuery(creatureQuerySchema, req)));
    },
  },
];
