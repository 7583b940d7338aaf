/**
 * State changes (every POST): never from another site's page, and with the
 * token when the server is reachable beyond this machine.
 */
import type { RequestHandler } from 'express';
import { timingSafeEqual } from 'node:crypto';
import { HttpError } from '../errors.ts';

function tokenMatches(got: string | undefined, token: string): boolean {
  // The scheme is case-insensitive (RFC 9110 §11.1): "bearer" and "BEARER" are "Bearer".
  const m = /^bearer +(.*)$/i.exec(got ?? '');
  if (!m) return false;
  const a = Buffer.from(m[1]);
  const b = Buffer.from(token);
  return a.length === b.length && timingSafeEqual(a, b);
}

/** `token` null: loopback, no token needed. */
export function stateChangeGuard(token: string | null): RequestHandler {
  return (req, _res, next) => {
    const origin = req.get('origin');
    if (origin !== undefined) {
      let same = false;
      try {
        same = new URL(origin).host === req.get('host');
      } catch {
        same = false;
      }
      if (!same) return next(new HttpError(403, `cross-origin request refused (Origin ${origin.slice(0, 100)})`, 'Origin'));
    }
    if (token !== null && !tokenMatches(req.get('authorization'), token)) {
      return next(new HttpError(401, 'this request needs the header "Authorization: Bearer <UPRIGHT_TOKEN>"', 'Authorization', { 'WWW-Authenticate': 'Bearer' }));
    }
    next();
  };
}
