/**
 * The JSON API over HTTP against a real server (server/app.ts): the happy
 * paths, and a battery of malformed and hostile requests, each answered with
 * the right 4xx and a JSON message, while a run keeps evolving and then
 * finishes with a complete archive.
 */
import { mkdirSync, writeFileSync } from 'node:fs';
import { hostname } from 'node:os';
import { join } from 'node:path';
import Database from 'better-sqlite3';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Archive } from '../server/archive.ts';
import { createServer, type UprightServer } from '../server/app.ts';
import { InlineEvaluator } from '../server/evaluator.ts';
import {
  creatureListSchema,
  creatureSchema,
  errorSchema,
  generationStatsListSchema,
  runListSchema,
  runSchema,
} from '../shared/api.ts';
import { call, rawRequest, tempDir, waitFor } from './helpers/server.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { sampleCreature } from './fixtures/archive-creatures.ts';
import { presetParams } from '../shared/evolution.ts';
import { importGalleryFile } from '../server/gallery.ts';

const tmp = tempDir('upright-api-');
const clientDir = join(tmp.dir, 'client');
const SECRET = 'TOP-SECRET-OUTSIDE-THE-CLIENT';
let server: UprightServer;
let base: string;
/** A run that finished before the hostile requests. */
let done: { id: number };
/** The run that evolves while they are answered. */
let live: { id: number };
const MAIN = { preset: 'quick', population: 8, generations: 3, seed: 3 } as const;
const GALLERY = join(__dirname, '../public/gallery.json.gz');

beforeAll(async () => {
  // a stand-in client, and a file next to it that must never be served
  mkdirSync(join(clientDir, 'assets'), { recursive: true });
  writeFileSync(join(clientDir, 'index.html'), '<!doctype html><title>stub dashboard</title>');
  writeFileSync(join(clientDir, 'viewer.html'), '<!doctype html><title>stub viewer</title>');
  writeFileSync(join(clientDir, 'assets', 'app.js'), 'console.log(1);');
  writeFileSync(join(clientDir, '.env'), SECRET);
  writeFileSync(join(tmp.dir, 'secret.txt'), SECRET);
  server = await createServer({ db: join(tmp.dir, 'api.db'), port: 0, evaluator: new InlineEvaluator(), clientDir });
  base = server.url;
  const r = await call(base, 'POST', '/api/runs', { json: { preset: 'quick', population: 3, elite: 1, generations: 1, seed: 9 } });
  expect(r.status).toBe(201);
  done = r.body;
  await waitFor('the small run to finish', async () => (await call(base, 'GET', `/api/runs/${done.id}`)).body.status === 'finished');
});

afterAll(async () => {
  await server?.close();
  tmp.remove();
});

const creatureCount = async (id: number) => (await call(base, 'GET', `/api/runs/${id}/creatures?limit=1000`)).body.length as number;

describe('the JSON API', () => {
  it('creates a run from a preset plus flat overrides and lists it', async () => {
    const r = await call(base, 'POST', '/api/runs', { json: MAIN });
    expect(r.status).toBe(201);
    const run = runSchema.parse(r.body);
    live = run;
    expect(r.headers.get('location')).toBe(`/api/runs/${run.id}`);
    expect(run).toMatchObject({ preset: 'quick', seed: 3, status: 'running', active: true });
    expect(run.params).toMatchObject({ population: 8, generations: 3, elite: 2 });

    const list = await call(base, 'GET', '/api/runs');
    expect(list.status).toBe(200);
    expect(runListSchema.parse(list.body).map((x) => x.id)).toEqual([run.id, done.id]); // newest first
    const one = await call(base, 'GET', `/api/runs/${run.id}`);
    expect(runSchema.parse(one.body).id).toBe(run.id);

    // security headers on every answer, no caching of API answers
    for (const h of ['x-content-type-options', 'x-frame-options', 'content-security-policy', 'referrer-policy']) expect(one.headers.get(h)).toBeTruthy();
    expect(one.headers.get('cache-control')).toBe('no-store');
    expect(one.headers.get('x-powered-by')).toBeNull();
  });

  it('answers malformed and hostile requests with the right 4xx and a message naming the field, while the run keeps going', async () => {
    await waitFor('the live run to archive a creature', async () => (await creatureCount(live.id)) > 0);
    const before = await creatureCount(live.id);
    const finishedCreature = (await call(base, 'GET', `/api/runs/${done.id}/creatures?generation=1&limit=1`)).body[0].id as number;
    const big = JSON.stringify({ preset: 'quick', pad: 'x'.repeat(100_000) });

    type Case = { name: string; method: string; path: string; json?: unknown; raw?: string; headers?: Record<string, string>; status: number; field?: string; message?: RegExp };
    const cases: Case[] = [
      // bodies
      { name: 'bad JSON', method: 'POST', path: '/api/runs', raw: '{"preset": "quick",', headers: { 'content-type': 'application/json' }, status: 400, field: 'body', message: /not valid JSON/ },
      { name: 'a JSON string, not an object', method: 'POST', path: '/api/runs', raw: '"quick"', headers: { 'content-type': 'application/json' }, status: 400, field: 'body', message: /must be a JSON object/ },
      { name: 'JSON null', method: 'POST', path: '/api/runs', raw: 'null', headers: { 'content-type': 'application/json' }, status: 400, field: 'body' },
      { name: 'a JSON array', method: 'POST', path: '/api/runs', json: [{ preset: 'quick' }], status: 400, field: 'body', message: /expected object/ },
      { name: 'empty object: no preset', method: 'POST', path: '/api/runs', json: {}, status: 400, field: 'preset' },
      { name: 'empty body', method: 'POST', path: '/api/runs', raw: '', headers: { 'content-type': 'application/json' }, status: 400, field: 'preset' },
      { name: 'unknown preset', method: 'POST', path: '/api/runs', json: { preset: 'galloper' }, status: 400, field: 'preset' },
      { name: 'population as a string', method: 'POST', path: '/api/runs', json: { preset: 'quick', population: '8' }, status: 400, field: 'population' },
      { name: 'population too small', method: 'POST', path: '/api/runs', json: { preset: 'quick', population: 1 }, status: 400, field: 'population' },
      { name: 'population huge', method: 'POST', path: '/api/runs', json: { preset: 'quick', population: 1e9 }, status: 400, field: 'population' },
      { name: 'population fractional', method: 'POST', path: '/api/runs', json: { preset: 'quick', population: 6.5 }, status: 400, field: 'population' },
      { name: 'generations zero', method: 'POST', path: '/api/runs', json: { preset: 'quick', generations: 0 }, status: 400, field: 'generations' },
      { name: 'generations too many', method: 'POST', path: '/api/runs', json: { preset: 'quick', generations: 100_000 }, status: 400, field: 'generations' },
      { name: 'population × generations too large', method: 'POST', path: '/api/runs', json: { preset: 'quick', population: 5000, generations: 1000 }, status: 400, field: 'generations' },
      { name: 'elite ≥ population', method: 'POST', path: '/api/runs', json: { preset: 'quick', population: 6, elite: 6 }, status: 400, field: 'elite' },
      { name: "the preset's elite ≥ the population given", method: 'POST', path: '/api/runs', json: { preset: 'quick', population: 2 }, status: 400, field: 'elite' },
      { name: 'unknown field', method: 'POST', path: '/api/runs', json: { preset: 'quick', mutationRate: 0.5 }, status: 400, field: 'mutationRate', message: /unknown field/ },
      { name: '__proto__ field', method: 'POST', path: '/api/runs', raw: '{"preset":"quick","__proto__":{"population":2}}', headers: { 'content-type': 'application/json' }, status: 400, field: '__proto__' },
      { name: 'nested object for a number', method: 'POST', path: '/api/runs', json: { preset: 'quick', dt: { $gt: 0 } }, status: 400, field: 'dt' },
      { name: 'dt too small', method: 'POST', path: '/api/runs', json: { preset: 'quick', dt: 1e-6 }, status: 400, field: 'dt' },
      { name: 'baseSeconds too long', method: 'POST', path: '/api/runs', json: { preset: 'quick', baseSeconds: 1e9 }, status: 400, field: 'baseSeconds' },
      { name: 'minScore a string', method: 'POST', path: '/api/runs', json: { preset: 'quick', minScore: 'high' }, status: 400, field: 'minScore' },
      { name: 'seed negative', method: 'POST', path: '/api/runs', json: { preset: 'quick', seed: -1 }, status: 400, field: 'seed' },
      { name: 'seed beyond 2^31', method: 'POST', path: '/api/runs', json: { preset: 'quick', seed: 2 ** 31 }, status: 400, field: 'seed' },
      { name: 'unknown Rapier build', method: 'POST', path: '/api/runs', json: { preset: 'quick', rapierBuild: 'native' }, status: 400, field: 'rapierBuild' },
      { name: 'text/plain body', method: 'POST', path: '/api/runs', raw: JSON.stringify({ preset: 'quick' }), headers: { 'content-type': 'text/plain' }, status: 415, field: 'Content-Type' },
      { name: 'no content type', method: 'POST', path: '/api/runs', raw: JSON.stringify({ preset: 'quick' }), status: 415, field: 'Content-Type' },
      // JSON is UTF-8: another charset once decoded the body into a garbled 400
      { name: 'JSON said to be UTF-16', method: 'POST', path: '/api/runs', raw: JSON.stringify({ preset: 'quick' }), headers: { 'content-type': 'application/json; charset=utf-16' }, status: 415, field: 'Content-Type', message: /UTF-8.*"utf-16"/ },
      { name: 'JSON said to be Latin-1', method: 'POST', path: '/api/runs', raw: JSON.stringify({ preset: 'quick' }), headers: { 'content-type': 'application/json;charset="ISO-8859-1"' }, status: 415, field: 'Content-Type' },
      { name: 'oversized body', method: 'POST', path: '/api/runs', raw: big, headers: { 'content-type': 'application/json' }, status: 413, field: 'body' },
      { name: 'a body on pause', method: 'POST', path: `/api/runs/${live.id}/pause`, json: { force: true }, status: 400, field: 'body' },
      { name: 'cross-site Origin', method: 'POST', path: '/api/runs', json: { preset: 'quick' }, headers: { origin: 'http://evil.example' }, status: 403, field: 'Origin' },
      // ids
      { name: 'non-numeric run id', method: 'GET', path: '/api/runs/abc', status: 400, field: 'id' },
      { name: 'run id zero', method: 'GET', path: '/api/runs/0', status: 400, field: 'id' },
      { name: 'negative run id', method: 'GET', path: '/api/runs/-1', status: 400, field: 'id' },
      { name: 'fractional run id', method: 'GET', path: '/api/runs/1.5', status: 400, field: 'id' },
      { name: 'huge run id', method: 'GET', path: '/api/runs/123456789012345678901234567890', status: 400, field: 'id' },
      { name: 'SQL in the id', method: 'GET', path: `/api/runs/${encodeURIComponent('1 OR 1=1')}`, status: 400, field: 'id' },
      { name: 'unknown run', method: 'GET', path: '/api/runs/99999', status: 404, field: 'id', message: /no run with id 99999/ },
      { name: 'generations of an unknown run', method: 'GET', path: '/api/runs/99999/generations', status: 404, field: 'id' },
      { name: 'pause an unknown run', method: 'POST', path: '/api/runs/99999/pause', status: 404, field: 'id' },
      { name: 'unknown creature', method: 'GET', path: '/api/creatures/99999999', status: 404, field: 'id', message: /no creature/ },
      { name: 'non-numeric creature id for the genome', method: 'GET', path: '/api/creatures/x1/genome', status: 400, field: 'id' },
      { name: 'bad percent-encoding', method: 'GET', path: '/api/runs/%zz', status: 400 },
      // query strings
      { name: 'limit too large', method: 'GET', path: `/api/runs/${live.id}/creatures?limit=100000`, status: 400, field: 'query.limit' },
      { name: 'limit 1e999', method: 'GET', path: `/api/runs/${live.id}/creatures?limit=1e999`, status: 400, field: 'query.limit' },
      { name: 'generation huge', method: 'GET', path: `/api/runs/${live.id}/creatures?generation=99999999999999999999`, status: 400, field: 'query.generation' },
      { name: 'generation negative', method: 'GET', path: `/api/runs/${live.id}/creatures?generation=-1`, status: 400, field: 'query.generation' },
      { name: 'generation empty', method: 'GET', path: `/api/runs/${live.id}/creatures?generation=`, status: 400, field: 'query.generation' },
      { name: 'generation hexadecimal', method: 'GET', path: `/api/runs/${live.id}/creatures?generation=0x1`, status: 400, field: 'query.generation' },
      { name: 'minFitness NaN', method: 'GET', path: `/api/runs/${live.id}/creatures?minFitness=NaN`, status: 400, field: 'query.minFitness' },
      { name: 'sort with SQL', method: 'GET', path: `/api/runs/${live.id}/creatures?sort=${encodeURIComponent('fitness; DROP TABLE creatures')}`, status: 400, field: 'query.sort' },
      { name: 'repeated parameter', method: 'GET', path: `/api/runs/${live.id}/creatures?limit=1&limit=2`, status: 400, field: 'query.limit' },
      { name: 'unknown query parameter', method: 'GET', path: `/api/runs/${live.id}/creatures?where=1`, status: 400, field: 'query.where' },
      { name: 'query on a run', method: 'GET', path: `/api/runs/${live.id}?verbose=1`, status: 400, field: 'query.verbose' },
      { name: 'contributions: generation not a number', method: 'GET', path: `/api/creatures/${finishedCreature}/contributions?generation=abc`, status: 400, field: 'query.generation' },
      { name: 'contributions: generation above the creature', method: 'GET', path: `/api/creatures/${finishedCreature}/contributions?generation=5`, status: 400, field: 'query.generation' },
      { name: 'contributions: unknown measure', method: 'GET', path: `/api/creatures/${finishedCreature}/contributions?measure=cultural`, status: 400, field: 'query.measure' },
      { name: 'pedigree: depth too large', method: 'GET', path: `/api/creatures/${finishedCreature}/pedigree?depth=1000000`, status: 400, field: 'query.depth' },
      { name: 'SSE: bad Last-Event-ID', method: 'GET', path: `/api/runs/${live.id}/events`, headers: { 'last-event-id': 'yesterday' }, status: 400, field: 'Last-Event-ID' },
      // methods and endpoints
      { name: 'DELETE a run', method: 'DELETE', path: `/api/runs/${live.id}`, status: 405, field: 'method' },
      { name: 'PUT on the run list', method: 'PUT', path: '/api/runs', json: { preset: 'quick' }, status: 405, field: 'method' },
      { name: 'GET on pause', method: 'GET', path: `/api/runs/${live.id}/pause`, status: 405, field: 'method' },
      { name: 'POST to a creature', method: 'POST', path: `/api/creatures/${finishedCreature}`, json: {}, status: 405, field: 'method' },
      { name: 'unknown endpoint', method: 'GET', path: '/api/admin', status: 404, message: /no such endpoint/ },
      { name: 'unknown action', method: 'POST', path: `/api/runs/${live.id}/delete`, status: 404 },
      { name: 'POST to a static page', method: 'POST', path: '/index.html', raw: 'x', status: 405, field: 'method' },
      // finished runs
      { name: 'pause a finished run', method: 'POST', path: `/api/runs/${done.id}/pause`, status: 409, message: /finished/ },
      { name: 'resume a finished run', method: 'POST', path: `/api/runs/${done.id}/resume`, status: 409, message: /finished/ },
      { name: 'stop a finished run', method: 'POST', path: `/api/runs/${done.id}/stop`, status: 409, message: /finished/ },
    ];
    expect(cases.length).toBeGreaterThanOrEqual(30);
    for (const c of cases) {
      const r = await call(base, c.method, c.path, { json: c.json, raw: c.raw, headers: c.headers });
      const where = `${c.name}: ${c.method} ${c.path.slice(0, 80)} → ${r.status} ${r.text.slice(0, 200)}`;
      expect(r.status, where).toBe(c.status);
      const err = errorSchema.safeParse(r.body);
      expect(err.success, where).toBe(true);
      expect(err.data!.error.length, where).toBeGreaterThan(5);
      if (c.field) {
        expect(err.data!.field, where).toBe(c.field);
        // the message names the field too
        expect(err.data!.error.toLowerCase(), where).toContain(c.field.replace(/^query\./, '').toLowerCase());
      }
      if (c.message) expect(err.data!.error, where).toMatch(c.message);
    }
    // none of it created a run
    expect((await call(base, 'GET', '/api/runs')).body.length).toBe(2);

    // hostile paths to static files: nothing outside the client directory, no dotfiles
    const traversal = [
      '/../secret.txt',
      '/../../../../etc/passwd',
      '/%2e%2e/secret.txt',
      '/%2e%2e%2fsecret.txt',
      '/assets/..%2f..%2fsecret.txt',
      '/assets/%2e%2e/%2e%2e/secret.txt',
      '/..%5csecret.txt',
      '/c/1/..%2f..%2f..%2fsecret.txt',
      '/.env',
      '/%2eenv',
      '/assets/app.js%00.html',
      '/index.html/..%2f..%2fsecret.txt',
    ];
    for (const p of traversal) {
      const r = await rawRequest(base, 'GET', p);
      const where = `GET ${p} → ${r.status} ${r.text.slice(0, 120)}`;
      expect(r.status, where).toBeGreaterThanOrEqual(400);
      expect(r.status, where).toBeLessThan(500);
      expect(r.text, where).not.toContain(SECRET);
      expect(r.text, where).not.toContain('root:');
      // under /c/ a malformed creature address gets the viewer page, which says what is wrong; elsewhere a JSON error
      if (p.startsWith('/c/')) expect(r.text, where).toContain('stub viewer');
      else expect(errorSchema.safeParse(JSON.parse(r.text)).success, where).toBe(true);
    }
    // DNS rebinding: a loopback server refuses other host names
    const rebound = await rawRequest(base, 'GET', '/api/runs', { host: 'evil.example:80' });
    expect(rebound.status).toBe(421);
    expect(JSON.parse(rebound.text).error).toMatch(/Host/);
    // the static files that exist are served
    expect((await rawRequest(base, 'GET', '/')).text).toContain('stub dashboard');
    expect((await rawRequest(base, 'GET', '/assets/app.js')).status).toBe(200);
    expect((await rawRequest(base, 'GET', `/c/${live.id}/1`)).text).toContain('stub viewer');
    // a malformed creature address gets the viewer, with 404, so that the page can say what is wrong (not raw JSON)
    for (const p of ['/c/abc/1', '/c/abc/def']) {
      const r = await rawRequest(base, 'GET', p);
      expect(r.status, p).toBe(404);
      expect(r.headers['content-type'], p).toMatch(/^text\/html/);
      expect(r.text, p).toContain('stub viewer');
    }

    // beyond loopback (here another loopback address stands in for it), state changes need the token
    const guarded = await createServer({ db: join(tmp.dir, 'guarded.db'), host: '127.0.0.2', port: 0, token: 's3cret-token', evaluator: new InlineEvaluator(), clientDir });
    try {
      const g = guarded.url;
      expect(g.startsWith('http://127.0.0.2:')).toBe(true);
      for (const headers of [{}, { authorization: 'Bearer wrong' }, { authorization: 'Bearer s3cret-token-and-more' }, { authorization: 's3cret-token' }, { authorization: 'Basic czNjcmV0LXRva2Vu' }] as Record<string, string>[]) {
        const r = await call(g, 'POST', '/api/runs', { json: { preset: 'quick', population: 3, elite: 1, generations: 1 }, headers });
        expect(r.status, JSON.stringify(headers)).toBe(401);
        expect(r.body.field).toBe('Authorization');
        expect(r.body.error).toMatch(/UPRIGHT_TOKEN/);
        expect(r.headers.get('www-authenticate')).toBe('Bearer');
        const p = await call(g, 'POST', '/api/runs/1/stop', { headers });
        expect(p.status).toBe(401);
      }
      // reads need no token; with it, a state change gets past the check (to a 404 here), whatever the scheme's case
      expect((await call(g, 'GET', '/api/runs')).status).toBe(200);
      for (const scheme of ['Bearer', 'bearer', 'BEARER']) {
        const ok = await call(g, 'POST', '/api/runs/424242/pause', { headers: { authorization: `${scheme} s3cret-token` } });
        expect(ok.status, scheme).toBe(404);
      }
      expect((await call(g, 'GET', '/api/runs')).body).toEqual([]);
      // a body in UTF-8, said so, gets past the Content-Type check (to the body's own 400 here)
      const utf8 = await call(g, 'POST', '/api/runs', {
        raw: JSON.stringify({ preset: 'quick', population: 1 }),
        headers: { authorization: 'Bearer s3cret-token', 'content-type': 'application/json; charset=UTF-8' },
      });
      expect(utf8.status, utf8.text).toBe(400);
      expect(utf8.body.field).toBe('population');
      await expect(createServer({ db: join(tmp.dir, 'x.db'), host: '127.0.0.3', port: 0, token: '', evaluator: new InlineEvaluator() })).rejects.toThrow(/UPRIGHT_TOKEN/);
    } finally {
      await guarded.close();
    }

    // Beyond loopback (every interface here) reads need no token, so the Host is checked there too, or a page
    // could read the archive through DNS rebinding: IP addresses, this machine's name, and the names allowed.
    const wide = await createServer({ db: join(tmp.dir, 'wide.db'), host: '0.0.0.0', port: 0, token: 's3cret-token', allowedHosts: ['upright.example'], evaluator: new InlineEvaluator(), clientDir });
    try {
      const port = new URL(wide.url).port;
      const at = `http://127.0.0.1:${port}`;
      const hosts: [string, number][] = [
        [`evil.example:${port}`, 421],
        ['evil.example', 421],
        [`upright.example.evil.example:${port}`, 421],
        [`127.0.0.1:${port}`, 200],
        [`192.168.1.20:${port}`, 200],
        [`[::1]:${port}`, 200],
        [`[fe80::1]:${port}`, 200],
        [`${hostname()}:${port}`, 200],
        [`upright.example:${port}`, 200],
        ['UPRIGHT.EXAMPLE', 200],
      ];
      for (const [host, status] of hosts) {
        for (const path of ['/api/runs', '/']) {
          const r = await rawRequest(at, 'GET', path, { host });
          expect(r.status, `${host} ${path}: ${r.text.slice(0, 200)}`).toBe(status);
          if (status === 421) expect(JSON.parse(r.text)).toMatchObject({ field: 'Host', error: expect.stringMatching(/UPRIGHT_HOSTS/) });
        }
      }
    } finally {
      await wide.close();
    }

    // the run was not disturbed: it went on meanwhile (or has already finished), and finishes complete
    const after = await call(base, 'GET', `/api/runs/${live.id}`);
    expect(after.body.status === 'running' || after.body.status === 'finished').toBe(true);
    await waitFor('the live run to finish', async () => (await call(base, 'GET', `/api/runs/${live.id}`)).body.status === 'finished');
    expect(await creatureCount(live.id)).toBeGreaterThan(before);
    expect(await creatureCount(live.id)).toBe(MAIN.population * (MAIN.generations + 1));
  });

  it('shows the finished run: generations, creatures with sort and filter, one creature, its genome, its genealogy', async () => {
    const gens = generationStatsListSchema.parse((await call(base, 'GET', `/api/runs/${live.id}/generations`)).body);
    expect(gens.map((g) => [g.generation, g.evaluated, g.complete])).toEqual([0, 1, 2, 3].map((g) => [g, 8, true]));
    for (const g of gens) expect(g.best).toBeGreaterThanOrEqual(g.mean);

    const g2 = creatureListSchema.parse((await call(base, 'GET', `/api/runs/${live.id}/creatures?generation=2&sort=fitness&order=desc`)).body);
    expect(g2.length).toBe(8);
    expect(g2.every((c) => c.generation === 2)).toBe(true);
    expect(g2.map((c) => c.fitness)).toEqual([...g2.map((c) => c.fitness)].sort((a, b) => b - a));
    expect(g2[0].id).toBe(gens[2].bestCreatureId);
    const threshold = g2[3].fitness;
    const above = creatureListSchema.parse((await call(base, 'GET', `/api/runs/${live.id}/creatures?generation=2&minFitness=${threshold}`)).body);
    expect(above.length).toBeGreaterThanOrEqual(4);
    expect(above.every((c) => c.fitness >= threshold)).toBe(true);
    const page = creatureListSchema.parse((await call(base, 'GET', `/api/runs/${live.id}/creatures?sort=index&order=asc&limit=3&offset=2`)).body);
    // by index, ties by generation: index 0 of generations 0..3, then index 1 of generation 0
    expect(page.map((c) => [c.index, c.generation])).toEqual([[0, 2], [0, 3], [1, 0]]);

    const best = await call(base, 'GET', `/api/creatures/${g2[0].id}`);
    expect(best.status).toBe(200);
    const c = creatureSchema.parse(best.body);
    expect(c).toMatchObject({ id: g2[0].id, runId: live.id, generation: 2, fitness: g2[0].fitness });
    expect(c.evaluation.generation).toBe(2);
    expect(c.evaluation.fitness.baseSeconds).toBe(2);
    expect(c.parentA).not.toBeNull();
    expect(typeof c.operator).toBe('string');
    expect(Object.keys(c.gait).length).toBeGreaterThan(3);

    const genome = await call(base, 'GET', `/api/creatures/${c.id}/genome`);
    expect(genome.status).toBe(200);
    expect(genome.headers.get('content-disposition')).toBe(`attachment; filename="upright-run${live.id}-creature${c.id}.json"`);
    expect(JSON.parse(genome.text)).toEqual(c.genome);

    const contributions = await call(base, 'GET', `/api/creatures/${c.id}/contributions?generation=0&measure=genetic`);
    expect(contributions.status).toBe(200);
    expect(contributions.body).toMatchObject({ creature: c.id, generation: 0, measure: 'genetic' });
    const sum = (contributions.body.ancestors as { contribution: number }[]).reduce((s, a) => s + a.contribution, 0);
    expect(sum).toBeCloseTo(1, 9);
    const pedigree = await call(base, 'GET', `/api/creatures/${c.id}/pedigree?depth=2`);
    expect(pedigree.status).toBe(200);
    expect(pedigree.body.nodes[0].id).toBe(c.id);
    expect(pedigree.body.nodes.every((n: { generation: number }) => n.generation >= 0)).toBe(true);
    const convergence = await call(base, 'GET', `/api/runs/${live.id}/convergence`);
    expect(convergence.status).toBe(200);
    expect(convergence.body.points.map((p: { generation: number }) => p.generation)).toEqual([1, 2, 3]);
    const csv = await call(base, 'GET', `/api/runs/${live.id}/phylogeny`);
    expect(csv.status).toBe(200);
    expect(csv.text.split('\n')[0]).toBe('id,ancestor_list,origin_time,fitness,operator');
  });

  it('pauses, resumes and stops a run', async () => {
    const r = await call(base, 'POST', '/api/runs', { json: { preset: 'quick', population: 6, generations: 2, seed: 11 } });
    expect(r.status).toBe(201);
    const id = r.body.id as number;
    await waitFor('a creature', async () => (await creatureCount(id)) > 0);
    const paused = await call(base, 'POST', `/api/runs/${id}/pause`);
    expect(paused.status).toBe(200);
    expect(paused.body).toMatchObject({ id, status: 'paused', active: false });
    const n = await creatureCount(id);
    expect((await call(base, 'POST', `/api/runs/${id}/pause`)).body.status).toBe('paused'); // idempotent
    expect(await creatureCount(id)).toBe(n);
    const resumed = await call(base, 'POST', `/api/runs/${id}/resume`, { json: {} });
    expect(resumed.status).toBe(200);
    expect(resumed.body).toMatchObject({ status: 'running', active: true });
    await waitFor('more creatures', async () => (await creatureCount(id)) > n);
    const stopped = await call(base, 'POST', `/api/runs/${id}/stop`);
    expect(stopped.status).toBe(200);
    expect(stopped.body).toMatchObject({ status: 'stopped', active: false });
    expect((await call(base, 'POST', `/api/runs/${id}/resume`)).status).toBe(409);
    expect((await call(base, 'POST', `/api/runs/${id}/stop`)).body.status).toBe('stopped');
  });
});

describe('a run\'s creature list', () => {
  it('is served without reading the genomes: a page lists a creature whose genome is unreadable, which alone answers 500', async () => {
    // Listing a page once inflated, parsed and validated every genome in it and sent none of them
    // (150-220 ms of the server's one thread per 1000 rows). A corrupt genome shows whether it still does.
    const db = join(tmp.dir, 'list.db');
    const kernel = await loadNodeKernel();
    const a = Archive.open(db);
    const r = a.createRun({ preset: 'quick', seed: 1, params: presetParams('quick') });
    const ids = [0, 1, 2].map((i) => a.insertCreature(sampleCreature(kernel, r.id, i)));
    a.setRunStatus(r.id, 'finished');
    a.close();
    const raw = new Database(db);
    raw.prepare('UPDATE creatures SET genome = ? WHERE id = ?').run(Buffer.from('not deflate data'), ids[1]);
    raw.close();
    const s = await createServer({ db, port: 0, evaluator: new InlineEvaluator(), clientDir });
    try {
      const list = await call(s.url, 'GET', `/api/runs/${r.id}/creatures?limit=1000`);
      expect(list.status, list.text).toBe(200);
      expect(creatureListSchema.parse(list.body).map((c) => c.id)).toEqual(ids);
      expect(list.body[1]).not.toHaveProperty('genome');
      expect((await call(s.url, 'GET', `/api/creatures/${ids[0]}`)).status).toBe(200);
      expect((await call(s.url, 'GET', `/api/creatures/${ids[1]}`)).status).toBe(500);
    } finally {
      await s.close();
    }
  });
});

describe('POST /api/runs/:id/extend', () => {
  const SMALL = { preset: 'quick', population: 3, elite: 1, seed: 12 } as const;
  /** What a refusal must leave as it was. */
  const state = async (id: number) => {
    const r = (await call(base, 'GET', `/api/runs/${id}`)).body;
    return { status: r.status, params: r.params, creatures: await creatureCount(id), generations: (await call(base, 'GET', `/api/runs/${id}/generations`)).body };
  };
  /** Each creature's place, making and score: equal for two runs that bred the same creatures. */
  const bred = async (id: number) =>
    creatureListSchema.parse((await call(base, 'GET', `/api/runs/${id}/creatures?sort=generation&limit=1000`)).body).map((c) => [c.generation, c.index, c.operator, c.elite, c.fitness]);

  it('breeds a finished run on to generation G, the same creatures as a run created with G, and refuses bad requests changing nothing', async () => {
    const created = await call(base, 'POST', '/api/runs', { json: { ...SMALL, generations: 1 } });
    const id = created.body.id as number;
    await waitFor('the run to finish', async () => (await call(base, 'GET', `/api/runs/${id}`)).body.status === 'finished');
    // a run the server never evolves, big enough that population × G passes the cap before G passes 1000
    const wide = server.archive.createRun({ preset: 'quick', seed: 1, params: presetParams('quick', { population: 5000, generations: 1 }) });
    server.archive.setRunStatus(wide.id, 'stopped');
    const before = await state(id);
    const wideBefore = await state(wide.id);

    type Case = { name: string; path?: string; json?: unknown; raw?: string; status: number; field?: string; message: RegExp };
    const cases: Case[] = [
      { name: 'G equal to the run\'s', json: { generations: 1 }, status: 400, field: 'generations', message: new RegExp(`more than run ${id}'s 1, got 1`) },
      { name: 'G below the run\'s', json: { generations: 0 }, status: 400, field: 'generations', message: /generations/ },
      { name: 'G fractional', json: { generations: 2.5 }, status: 400, field: 'generations', message: /expected int/ },
      { name: 'G a string', json: { generations: '3' }, status: 400, field: 'generations', message: /expected number/ },
      { name: 'G over the bound of POST /api/runs', json: { generations: 1001 }, status: 400, field: 'generations', message: /<=1000/ },
      { name: 'population × G over the cap', path: `/api/runs/${wide.id}/extend`, json: { generations: 201 }, status: 400, field: 'generations', message: /population × generations must not exceed 1,000,000 \(got 5000 × 201\)/ },
      { name: 'no generations', json: {}, status: 400, field: 'generations', message: /expected number/ },
      { name: 'an empty body', raw: '', status: 400, field: 'generations', message: /expected number/ },
      { name: 'another field too', json: { generations: 3, population: 5 }, status: 400, field: 'population', message: /unknown field/ },
      { name: 'a JSON array', json: [3], status: 400, field: 'body', message: /expected object/ },
      { name: 'unknown run', path: '/api/runs/99999/extend', json: { generations: 3 }, status: 404, field: 'id', message: /no run with id 99999/ },
      { name: 'malformed id', path: '/api/runs/x1/extend', json: { generations: 3 }, status: 400, field: 'id', message: /id must be a positive integer/ },
    ];
    for (const c of cases) {
      const r = await call(base, 'POST', c.path ?? `/api/runs/${id}/extend`, c.raw === undefined ? { json: c.json } : { raw: c.raw, headers: { 'content-type': 'application/json' } });
      const where = `${c.name} → ${r.status} ${r.text.slice(0, 200)}`;
      expect(r.status, where).toBe(c.status);
      expect(r.body.field, where).toBe(c.field);
      expect(r.body.error, where).toMatch(c.message);
    }
    expect(await state(id)).toEqual(before);
    expect(await state(wide.id)).toEqual(wideBefore);
    expect(server.manager.isActive(wide.id)).toBe(false);

    const r = await call(base, 'POST', `/api/runs/${id}/extend`, { json: { generations: 3 } });
    expect(r.status, r.text).toBe(200);
    expect(runSchema.parse(r.body)).toMatchObject({ id, status: 'running', active: true, params: { ...before.params, generations: 3 } });
    await waitFor('the extended run to finish', async () => (await call(base, 'GET', `/api/runs/${id}`)).body.status === 'finished');
    const gens = generationStatsListSchema.parse((await call(base, 'GET', `/api/runs/${id}/generations`)).body);
    expect(gens.map((g) => [g.generation, g.evaluated, g.complete])).toEqual([0, 1, 2, 3].map((g) => [g, 3, true]));
    expect((await call(base, 'GET', `/api/runs/${id}`)).body.generationsDone).toBe(4);

    const fresh = await call(base, 'POST', '/api/runs', { json: { ...SMALL, generations: 3 } });
    await waitFor('the fresh run to finish', async () => (await call(base, 'GET', `/api/runs/${fresh.body.id}`)).body.status === 'finished');
    expect(await bred(id)).toEqual(await bred(fresh.body.id));
  });

  it('refuses a run evolving in the server (pause it first) and a gallery excerpt with 409, changing nothing', async () => {
    // long enough to be evolving still when asked; stopped in the end
    const created = await call(base, 'POST', '/api/runs', { json: { preset: 'quick', population: 20, generations: 50, seed: 4 } });
    const id = created.body.id as number;
    await waitFor('a creature', async () => (await creatureCount(id)) > 0);
    const r = await call(base, 'POST', `/api/runs/${id}/extend`, { json: { generations: 60 } });
    expect(r.status, r.text).toBe(409);
    expect(r.body.error).toMatch(new RegExp(`run ${id} is evolving: pause it first`));
    const now = (await call(base, 'GET', `/api/runs/${id}`)).body;
    expect(now).toMatchObject({ status: 'running', active: true, params: { generations: 50 } });
    // paused, the same request is taken, and the run evolves on
    expect((await call(base, 'POST', `/api/runs/${id}/pause`)).body.status).toBe('paused');
    const n = await creatureCount(id);
    const ok = await call(base, 'POST', `/api/runs/${id}/extend`, { json: { generations: 60 } });
    expect(ok.status, ok.text).toBe(200);
    expect(ok.body).toMatchObject({ status: 'running', active: true, params: { generations: 60 } });
    await waitFor('more creatures', async () => (await creatureCount(id)) > n);
    expect((await call(base, 'POST', `/api/runs/${id}/stop`)).body.status).toBe('stopped');

    // a gallery run holds only some creatures of each generation: the next one could not be bred from them
    const [galleryRun] = importGalleryFile(server.archive, GALLERY).runs;
    const before = await state(galleryRun);
    const note = (await call(base, 'GET', `/api/runs/${galleryRun}`)).body.note;
    const g = await call(base, 'POST', `/api/runs/${galleryRun}/extend`, { json: { generations: before.params.generations + 1 } });
    expect(g.status, g.text).toBe(409);
    expect(g.body.error).toMatch(/excerpt/);
    expect(await state(galleryRun)).toEqual(before);
    expect((await call(base, 'GET', `/api/runs/${galleryRun}`)).body.note).toBe(note);
  });
});
