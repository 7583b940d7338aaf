/** Endpoints that take no query string refuse one before anything else (docs/api.md: query strings are checked strictly). */
import type { RequestHandler } from 'express';
import { z } from 'zod';
import { parseQuery } from '../validate.ts';

const emptyQuery = z.object({}).strict();

export const noQuery: RequestHandler = (req, _res, next) => {
  parseQuery(emptyQuery, req);
  next();
};
