/**
 * The one error handler at the HTTP edge: every error, from a middleware, a
 * router or the domain, becomes `errorSchema` JSON ({error, field?}) with its
 * status. Domain errors carry a kind, mapped to a status here and nowhere else.
 */
import type { ErrorRequestHandler } from 'express';
import { DomainError, type DomainErrorKind } from '../errors.ts';
import { HttpError } from './errors.ts';
import { BODY_LIMIT_BYTES } from './middleware/body.ts';

const STATUS_OF: Record<DomainErrorKind, { status: number; headers?: Record<string, string> }> = {
  invalid: { status: 400 },
  'not-found': { status: 404 },
  conflict: { status: 409 },
  busy: { status: 429 },
  // only the gait classes are unavailable for now, and they are free again within seconds
  unavailable: { status: 503, headers: { 'Retry-After': '2' } },
};

interface Answer {
  status: number;
  body: { error: string; field?: string };
  headers?: Readonly<Record<string, string>>;
}

/** What body-parser and Express throw: an HTTP-ish error with a `type` naming the failure. */
interface ParserError {
  status?: number;
  type?: string;
  message?: string;
  expose?: boolean;
  body?: unknown;
}

const withField = (message: string, field?: string) => ({ error: message, ...(field ? { field } : {}) });

function answerFor(err: unknown): Answer | null {
  if (err instanceof HttpError) return { status: err.status, body: withField(err.message, err.field), headers: err.headers };
  if (err instanceof DomainError) {
    const { status, headers } = STATUS_OF[err.kind];
    return { status, body: withField(err.message, err.field), headers };
  }
  const e = (typeof err === 'object' && err !== null ? err : {}) as ParserError;
  if (e.type === 'entity.parse.failed') {
    const text = String(e.body ?? '').trim();
    const body = /^[[{]/.test(text) || text === ''
      ? { error: `the request body is not valid JSON: ${e.message ?? ''}`.trim(), field: 'body' }
      : { error: `the request body must be a JSON object, got ${JSON.stringify(text.slice(0, 40))}`, field: 'body' };
    return { status: 400, body };
  }
  if (e.type === 'entity.too.large') return { status: 413, body: { error: `the request body is too large (limit ${BODY_LIMIT_BYTES} bytes)`, field: 'body' } };
  if (e.type === 'encoding.unsupported' || e.type === 'charset.unsupported') {
    return { status: 415, body: { error: e.message ?? 'unsupported encoding', field: 'Content-Encoding' } };
  }
  // e.g. a malformed percent-encoding in the path (Express's 400)
  if (typeof e.status === 'number' && e.status >= 400 && e.status < 500) {
    return { status: e.status, body: { error: e.expose !== false && e.message ? e.message : 'bad request' } };
  }
  return null;
}

export const errorMapper: ErrorRequestHandler = (err: unknown, req, res, _next) => {
  const answer = answerFor(err);
  if (!answer) console.error(`upright: internal error on ${req.method} ${req.originalUrl.slice(0, 200)}:`, err);
  const { status, body, headers } = answer ?? { status: 500, body: { error: 'internal error' } };
  // an event stream that fails after its first bytes can only be ended
  if (res.headersSent) {
    res.end();
    return;
  }
  for (const [k, v] of Object.entries(headers ?? {})) res.setHeader(k, v);
  res.setHeader('Cache-Control', 'no-store');
  res.status(status).json(body);
};
