/**
 * A run's Server-Sent Events (GET /api/runs/:id/events), checked against the
 * shared/api.ts schemas. The EventSource resumes by itself with Last-Event-ID
 * after a dropped connection; each (re)connection starts with a snapshot of
 * the run. `live` shows the connection's state.
 */
import type { z } from 'zod';
import {
  type ProgressEvent,
  type SnapshotEvent,
  type StatusEvent,
  generationEventSchema,
  progressEventSchema,
  snapshotEventSchema,
  statusEventSchema,
} from '../../shared/api.ts';
import { eventsUrl } from './api.ts';

export interface RunEventHandlers {
  snapshot(s: SnapshotEvent): void;
  progress(p: ProgressEvent): void;
  generation(g: z.infer<typeof generationEventSchema>): void;
  status(s: StatusEvent): void;
  /** An event that did not match its schema. */
  error(message: string): void;
}

export interface RunEvents {
  /** Connects, unless connected already. */
  open(): void;
  /** Disconnects and clears the live label. */
  close(): void;
  /** Disconnects only (the view is going away). */
  dispose(): void;
}

export function runEvents(id: number, live: HTMLElement, on: RunEventHandlers): RunEvents {
  let source: EventSource | null = null;

  const parseData = <T>(schema: z.ZodType<T>, e: MessageEvent): T | null => {
    try {
      const r = schema.safeParse(JSON.parse(e.data as string));
      if (r.success) return r.data;
      on.error(`unexpected ${e.type} event: ${r.error.issues[0].path.join('.')}: ${r.error.issues[0].message}`);
    } catch {
      on.error(`unreadable ${e.type} event`);
    }
    return null;
  };
  const listen = <T>(es: EventSource, name: string, schema: z.ZodType<T>, handle: (data: T) => void) =>
    es.addEventListener(name, (e) => {
      const data = parseData(schema, e as MessageEvent);
      if (data) handle(data);
    });

  return {
    open() {
      if (source) return;
      const es = new EventSource(eventsUrl(id));
      source = es;
      es.addEventListener('open', () => {
        live.textContent = 'live';
        live.className = 'live on';
      });
      es.addEventListener('error', () => {
        if (es.readyState === EventSource.CLOSED) {
          live.textContent = 'disconnected';
          source = null;
        } else live.textContent = 'reconnecting…';
        live.className = 'live off';
      });
      listen(es, 'snapshot', snapshotEventSchema, on.snapshot);
      listen(es, 'progress', progressEventSchema, on.progress);
      listen(es, 'generation', generationEventSchema, on.generation);
      listen(es, 'status', statusEventSchema, on.status);
    },
    close() {
      source?.close();
      source = null;
      live.textContent = '';
      live.className = 'live';
    },
    dispose() {
      source?.close();
      source = null;
    },
  };
}
