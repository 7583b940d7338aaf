/** GET /api/engines/ode.wasm: ODE's WebAssembly engine, for the browser to replay ODE creatures with the workers' bytes. */
import { readOdeBytes, odeEngineMissing } from '../../node-engine.ts';
import type { Endpoint } from '../endpoint.ts';
import { HttpError } from '../errors.ts';

export const engineRoutes: readonly Endpoint[] = [
  {
    method: 'GET',
    path: '/engines/ode.wasm',
    handle: (_ctx, _req, res) => {
      const missing = odeEngineMissing();
      if (missing) throw new HttpError(404, missing);
      const bytes = readOdeBytes();
      res.type('application/wasm').send(Buffer.from(bytes.buffer, bytes.byteOffset, bytes.byteLength));
    },
  },
];
