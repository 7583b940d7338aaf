/**
 * Reading a request's inputs with the zod schemas of shared/api.ts: a bad one
 * is an 'invalid' DomainError whose message and field name the input.
 */
import type { Request } from 'express';
import type { z } from 'zod';
import { DomainError } from '../errors.ts';

/** The first issue as a sentence naming its field: `prefix.path` (query parameters), `path` (body fields), or `root` for the input as a whole. */
function zodMessage(e: z.ZodError, prefix?: string, root?: string): { message: string; field?: string } {
  const i = e.issues[0];
  const path = i.path.map(String);
  if (i.code === 'unrecognized_keys') {
    const keys = i.keys.map((k) => (prefix ? `${prefix}.${k}` : k));
    return { message: `unknown field${keys.length > 1 ? 's' : ''}: ${keys.join(', ')}`, field: keys[0] };
  }
  const field = path.length ? (prefix ? `${prefix}.${path.join('.')}` : path.join('.')) : (prefix ?? root);
  const message = i.message.replace(/^Invalid input: /, '');
  return { message: field ? `${field}: ${message}` : message, field };
}

function parse<T>(schema: z.ZodType<T>, data: unknown, prefix?: string, root?: string): T {
  const r = schema.safeParse(data);
  if (!r.success) {
    const { message, field } = zodMessage(r.error, prefix, root);
    throw new DomainError('invalid', message, field);
  }
  return r.data;
}

/** The JSON body; fields are named as they are (`population`), the body as a whole `body`. */
export const parseBody = <T>(schema: z.ZodType<T>, req: Request): T => parse(schema, req.body, undefined, 'body');

/** The query string; parameters are named `query.NAME`. */
export const parseQuery = <T>(schema: z.ZodType<T>, req: Request): T => parse(schema, req.query, 'query');

/** A path parameter holding an id: a positive integer of at most 15 digits. */
export function idParam(req: Request, name: string): number {
  const raw = String(req.params[name]);
  if (!/^[1-9]\d{0,14}$/.test(raw)) throw new DomainError('invalid', `${name} must be a positive integer, got "${raw.slice(0, 40)}"`, name);
  return Number(raw);
}
