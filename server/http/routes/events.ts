/**
 * GET /api/runs/:id/events: a run's progress as Server-Sent Events (docs/api.md,
 * "Events"): a snapshot, the kept events after the client's Last-Event-ID, then
 * the live ones, with a keep-alive comment so proxies keep the stream open.
 */
import { z } from 'zod';
import { DomainError } from '../../errors.ts';
import type { RunEvent } from '../../runs.ts';
import type { Endpoint } from '../endpoint.ts';
import { parseQuery } from '../validate.ts';
import { runOf } from './runs.ts';

const eventsQuery = z.object({ lastEventId: z.string().optional() }).strict();

export const eventRoutes: readonly Endpoint[] = [
  {
    method: 'GET',
    path: '/runs/:id/events',
    takesQuery: true,
    handle: (ctx, req, res) => {
      const run = runOf(ctx, req);
      const q = parseQuery(eventsQuery, req);
      // the header is what EventSource sends on reconnecting; the query is for a first connection
      const header = req.get('last-event-id');
      const raw = header ?? q.lastEventId;
      let after = 0;
      if (raw !== undefined && raw !== '') {
        if (!/^\d{1,16}$/.test(raw.trim())) {
          const field = header !== undefined ? 'Last-Event-ID' : 'query.lastEventId';
          throw new DomainError('invalid', `${field} must be an event id (a whole number), got "${raw.slice(0, 40)}"`, field);
        }
        after = Number(raw.trim());
      }
      req.socket.setTimeout(0);
      req.socket.setNoDelay(true);
      res.writeHead(200, {
        'Content-Type': 'text/event-stream; charset=utf-8',
        'Cache-Control': 'no-store, no-transform',
        Connection: 'keep-alive',
        'X-Accel-Buffering': 'no',
      });
      const send = (e: RunEvent) => res.write(`id: ${e.id}\nevent: ${e.event}\ndata: ${JSON.stringify(e.data)}\n\n`);
      const { events, missed } = ctx.manager.eventsSince(run.id, after);
      // a snapshot first (without an id, so it does not move the client's Last-Event-ID): a client can always resync from it
      res.write(`retry: 2000\nevent: snapshot\ndata: ${JSON.stringify(ctx.manager.snapshot(run.id, missed))}\n\n`);
      for (const e of events) send(e);
      const unsubscribe = ctx.manager.subscribe((e) => {
        if (e.runId === run.id) send(e);
      });
      const keepAlive = setInterval(() => res.write(`: keep-alive\n\n`), ctx.keepAliveMs);
      const end = () => {
        clearInterval(keepAlive);
        unsubscribe();
      };
      req.on('close', end);
      res.on('error', end);
    },
  },
];
