/** GET /api/health: the server is up and answering (for a probe or a proxy's health check). */
import type { Endpoint } from '../endpoint.ts';

export const healthRoutes: readonly Endpoint[] = [
  {
    method: 'GET',
    path: '/health',
    handle: (_ctx, _req, res) => {
      res.json({ ok: true });
    },
  },
];
