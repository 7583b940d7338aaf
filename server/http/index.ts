/**
 * The HTTP app, composed: security headers and the Host check on everything;
 * under /api the routers' endpoints (validated with shared/api.ts's schemas),
 * each path answering 405 to other methods and any other path 404; then the
 * built client; and one error mapper at the edge for every failure.
 */
import express, { type Express } from 'express';
import { type ApiContext, type Endpoint, mount } from './endpoint.ts';
import { errorMapper } from './error-mapper.ts';
import { HttpError } from './errors.ts';
import { serveClient } from './client-files.ts';
import { hostCheck } from './middleware/host-check.ts';
import { noStore } from './middleware/no-store.ts';
import { securityHeaders } from './middleware/security-headers.ts';
import { stateChangeGuard } from './middleware/state-change-guard.ts';
import { creatureRoutes } from './routes/creatures.ts';
import { engineRoutes } from './routes/engines.ts';
import { eventRoutes } from './routes/events.ts';
import { genealogyRoutes } from './routes/genealogy.ts';
import { healthRoutes } from './routes/health.ts';
import { runRoutes } from './routes/runs.ts';

export type { ApiContext } from './endpoint.ts';

/** Every endpoint under /api, as declared by its router (docs/api.md documents exactly these: tests/api-docs.test.ts). */
export const API_ENDPOINTS: readonly Endpoint[] = [...healthRoutes, ...runRoutes, ...creatureRoutes, ...genealogyRoutes, ...eventRoutes, ...engineRoutes];

export interface AppOptions {
  readonly ctx: ApiContext;
  /** The address the server listens on (for the Host check). */
  readonly host: string;
  /** Host names allowed beyond loopback besides the defaults (UPRIGHT_HOSTS). */
  readonly allowedHosts: readonly string[];
  /** The token state changes need; null on loopback. */
  readonly token: string | null;
  readonly clientDir: string;
}

export function buildApp(o: AppOptions): Express {
  const app = express();
  app.disable('x-powered-by');
  app.set('etag', false);
  app.set('query parser', 'simple');
  app.use(securityHeaders, hostCheck(o.host, o.allowedHosts));

  const api = express.Router();
  api.use(noStore);
  mount(api, API_ENDPOINTS, o.ctx, stateChangeGuard(o.token));
  api.use((req, _res, next) => {
    next(new HttpError(404, `no such endpoint: ${req.method} /api${req.path.slice(0, 200)}`));
  });
  app.use('/api', api);

  serveClient(app, o.clientDir);
  app.use(errorMapper);
  return app;
}
