/**
 * Errors of the domain (runs, creatures, genealogy, gait classes) say what
 * went wrong in the domain's words, never as an HTTP status: the one error
 * mapper at the HTTP edge (server/http/error-mapper.ts) turns a kind into a
 * status, and the CLI can read the same errors without knowing HTTP.
 */
export type DomainErrorKind =
  /** The input is wrong, or its parts do not fit together. */
  | 'invalid'
  /** No such run or creature. */
  | 'not-found'
  /** The thing's state does not allow it (e.g. resuming a stopped run). */
  | 'conflict'
  /** A limit of work at once is reached (e.g. runs evolving): try after freeing one. */
  | 'busy'
  /** Cannot answer now (a queue is full, or the server is closing): try again shortly. */
  | 'unavailable';

export class DomainError extends Error {
  constructor(
    readonly kind: DomainErrorKind,
    message: string,
    /** The input the error is about, when there is one (a field name). */
    readonly field?: string,
  ) {
    super(message);
  }
}
