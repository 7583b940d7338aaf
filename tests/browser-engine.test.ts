/**
 * client/common/engine.ts, the pages' engine loader, run in Node with the
 * page's fetch and document stood in for: one engine per Rapier build and
 * physics engine for the page (the dashboard films creature after creature),
 * and a failed load is not kept, so the next creature tries again.
 */
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { odeBuildUnavailable } from '../server/ode-build.ts';
import { readKernelBytes, readOdeBytes } from '../server/node-engine.ts';

let requests: string[] = [];
let odeThere = true;

beforeEach(() => {
  requests = [];
  odeThere = true;
  vi.resetModules();
  vi.stubGlobal('document', { baseURI: 'http://127.0.0.1:9/dashboard/' });
  vi.stubGlobal('fetch', async (url: string) => {
    requests.push(String(url));
    if (String(url).includes('kernel')) return new Response(readKernelBytes(), { status: 200 });
    if (odeThere && String(url).endsWith('/dashboard/ode-engine.wasm')) return new Response(readOdeBytes(), { status: 200 });
    return new Response(JSON.stringify({ error: 'ODE is not built here: npm run build:ode' }), { status: 409, statusText: 'Conflict' });
  });
});

afterEach(() => {
  vi.unstubAllGlobals();
});

describe('the pages load each engine once', () => {
  it('gives the same Rapier engine to every creature of a build, and another for another build', async () => {
    const { loadBrowserEngine } = await import('../client/common/engine.ts');
    const a = await loadBrowserEngine({ rapierBuild: 'compat' });
    const b = await loadBrowserEngine({ rapierBuild: 'compat' });
    expect(b).toBe(a);
    expect(a.ode).toBeUndefined();
    const other = await loadBrowserEngine({ rapierBuild: 'simd-compat' });
    expect(other).not.toBe(a);
    expect(other.build).toBe('simd-compat');
    // the kernel's bytes are fetched once for the page
    expect(requests.filter((u) => u.includes('kernel'))).toHaveLength(1);
  });

  it.skipIf(odeBuildUnavailable())('compiles ODE once for every ODE creature, and tries again after a failed load', async () => {
    const { loadBrowserEngine } = await import('../client/common/engine.ts');
    odeThere = false;
    // not beside the pages, and the API refuses: the error says why, and nothing is kept
    await expect(loadBrowserEngine({ rapierBuild: 'compat', engine: 'ode' })).rejects.toThrow(/ODE's engine \(409 Conflict\): ODE is not built here/);
    expect(requests.filter((u) => u.includes('ode'))).toEqual(['http://127.0.0.1:9/dashboard/ode-engine.wasm', 'http://127.0.0.1:9/dashboard/api/engines/ode.wasm']);
    odeThere = true;
    const a = await loadBrowserEngine({ rapierBuild: 'compat', engine: 'ode' });
    expect(a.ode).toBeDefined();
    expect(await loadBrowserEngine({ rapierBuild: 'compat', engine: 'ode' })).toBe(a);
    expect(requests.filter((u) => u.includes('ode'))).toHaveLength(3);
    // a Rapier creature of the same build has an engine without ODE
    expect((await loadBrowserEngine({ rapierBuild: 'compat' })).ode).toBeUndefined();
  });
});
