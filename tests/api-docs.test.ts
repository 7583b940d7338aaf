/**
 * docs/api.md documents exactly the endpoints the routers declare
 * (server/http/routes/*.ts, collected in API_ENDPOINTS): every endpoint has
 * its heading, and no heading names an endpoint that does not exist.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { API_ENDPOINTS } from '../server/http/index.ts';

/**
 * The endpoints named by the page's `### ` headings: "`METHOD /api/PATH?QUERY`",
 * optionally followed by sibling paths that replace the last segment
 * ("`POST /api/runs/:id/pause` · `/resume` · `/stop`").
 */
function documentedEndpoints(markdown: string): string[] {
  const out: string[] = [];
  for (const line of markdown.split('\n')) {
    if (!line.startsWith('### ')) continue;
    const [first, ...siblings] = [...line.matchAll(/`([^`]+)`/g)].map((m) => m[1]);
    const m = /^(GET|POST|PUT|PATCH|DELETE) (\/api\/\S*)$/.exec(first ?? '');
    if (!m) continue;
    const [, method, pathAndQuery] = m;
    const path = pathAndQuery.replace(/\?.*$/, '');
    out.push(`${method} ${path}`);
    for (const s of siblings) out.push(`${method} ${path.replace(/\/[^/]+$/, s)}`);
  }
  return out;
}

describe('docs/api.md', () => {
  const documented = documentedEndpoints(readFileSync(new URL('../docs/api.md', import.meta.url), 'utf8'));
  const declared = API_ENDPOINTS.map((e) => `${e.method} /api${e.path}`);

  it('reads the headings it is meant to (sanity check of the parser)', () => {
    expect(documented).toContain('POST /api/runs/:id/stop');
    expect(documented).toContain('GET /api/creatures/:id/contributions');
  });

  it('documents every endpoint the routers declare', () => {
    expect(declared.filter((e) => !documented.includes(e))).toEqual([]);
  });

  it('documents no endpoint that does not exist, and none twice', () => {
    expect(documented.filter((e) => !declared.includes(e))).toEqual([]);
    expect(documented.length).toBe(new Set(documented).size);
  });

  it('the routers declare each endpoint once', () => {
    expect(declared.length).toBe(new Set(declared).size);
  });
});
