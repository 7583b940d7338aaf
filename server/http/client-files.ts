/**
 * The built client: its files, the viewer page at /c/RUN/CREATURE, a note when
 * it is not built, and the answer for any other path (404, or 405 for a method
 * other than GET or HEAD).
 */
import express, { type Express } from 'express';
import { existsSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { basename, join } from 'node:path';
import { HttpError } from './errors.ts';

export function serveClient(app: Express, clientDir: string): void {
  if (existsSync(join(clientDir, 'index.html'))) {
    const viewer = join(clientDir, 'viewer.html');
    // The viewer's asset URLs are relative ('./assets/…'): a <base> back to the
    // app root, relative so that a path prefix still works, makes them resolve
    // from /c/RUN/CREATURE, for the browser's preload scanner too.
    // A malformed address (/c/abc/def) gets the viewer too, with 404: the page says what is wrong with it.
    app.get('/c/:run/:creature', async (req, res, next) => {
      const wellFormed = /^\d{1,15}$/.test(String(req.params.run)) && /^\d{1,15}$/.test(String(req.params.creature));
      let html: string;
      try {
        html = await readFile(viewer, 'utf8');
      } catch {
        return next(new HttpError(404, 'the viewer is not built'));
      }
      const up = req.path.endsWith('/') ? '../../../' : '../../';
      res.setHeader('Cache-Control', 'no-cache');
      res.status(wellFormed ? 200 : 404).type('html').send(html.replace(/<head(\s[^>]*)?>/i, (m) => `${m}\n    <base href="${up}" />`));
    });
    app.use(
      express.static(clientDir, {
        index: 'index.html',
        dotfiles: 'ignore',
        redirect: false,
        setHeaders: (res, path) => {
          // hashed bundles never change; pages are checked each time
          if (/[\\/]assets[\\/]/.test(path) && basename(path) !== 'index.html') res.setHeader('Cache-Control', 'public, max-age=31536000, immutable');
          else res.setHeader('Cache-Control', 'no-cache');
        },
      }),
    );
  } else {
    app.get('/', (_req, res) => {
      res.type('text/plain').send(`The client is not built: run "npm run build" (looked in ${clientDir}). The API is at /api.`);
    });
  }
  // browsers ask for it on every page; without an icon in the client, answer "none" rather than an error
  app.get('/favicon.ico', (_req, res) => {
    res.setHeader('Cache-Control', 'public, max-age=86400');
    res.status(204).end();
  });
  app.use((req, _res, next) => {
    const allowed = req.method === 'GET' || req.method === 'HEAD';
    if (!allowed) return next(new HttpError(405, `method ${req.method} is not allowed on ${req.path.slice(0, 200)}`, 'method', { Allow: 'GET, HEAD' }));
    next(new HttpError(404, `not found: ${req.path.slice(0, 200)}`));
  });
}
