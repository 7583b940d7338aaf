/**
 * Errors only HTTP has: a wrong Host, Origin, token, method, media type, or a
 * path that is no endpoint. They know their status and headers; everything
 * the domain refuses is a DomainError with a kind instead (server/errors.ts),
 * and error-mapper.ts is the one place that turns either into an answer.
 */
export class HttpError extends Error {
  constructor(
    readonly status: number,
    message: string,
    /** The header or input the error is about (`Host`, `Origin`, `method`, …). */
    readonly field?: string,
    readonly headers?: Readonly<Record<string, string>>,
  ) {
    super(message);
  }
}
