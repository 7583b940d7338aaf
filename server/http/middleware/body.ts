/** Request bodies: a JSON object for the endpoints that take one, none (or {}) for the actions. */
import express, { type RequestHandler } from 'express';
import { DomainError } from '../../errors.ts';
import { HttpError } from '../errors.ts';

/** Request bodies larger than this are refused with 413. */
export const BODY_LIMIT_BYTES = 16 * 1024;

const parseJson = express.json({ limit: BODY_LIMIT_BYTES, strict: true });

export const jsonBody: RequestHandler[] = [
  (req, _res, next) => {
    if (!req.is('application/json')) {
      return next(new HttpError(415, `the request body must be JSON with "Content-Type: application/json" (got ${JSON.stringify(req.get('content-type') ?? 'none')})`, 'Content-Type'));
    }
    // JSON is UTF-8 (RFC 8259 §8.1); another charset would be decoded into a garbled body
    const charset = /;\s*charset\s*=\s*"?([^";\s]*)/i.exec(req.get('content-type') ?? '')?.[1];
    if (charset !== undefined && !/^utf-?8$/i.test(charset)) {
      return next(new HttpError(415, `the request body must be UTF-8 JSON: Content-Type names charset ${JSON.stringify(charset.slice(0, 40))}`, 'Content-Type'));
    }
    next();
  },
  parseJson,
];

export const noBody: RequestHandler[] = [
  parseJson,
  (req, _res, next) => {
    const b = req.body as unknown;
    if (b !== undefined && !(typeof b === 'object' && b !== null && !Array.isArray(b) && Object.keys(b).length === 0)) {
      return next(new DomainError('invalid', 'this endpoint takes no request body (or {})', 'body'));
    }
    next();
  },
];
