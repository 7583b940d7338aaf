/**
 * The browser client built once per test run, by whichever test file asks
 * first; the others (in other worker processes) wait for it. The folder is
 * shared, so tests only read it.
 */
import { existsSync, mkdirSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { setTimeout as sleep } from 'node:timers/promises';
import { inject } from 'vitest';
import { buildClient } from '../../server/build-client.ts';

export async function builtClient(): Promise<string> {
  const root = inject('clientBuildRoot');
  const out = join(root, 'client');
  const done = join(root, 'built');
  const lock = join(root, 'building');
  for (;;) {
    if (existsSync(done)) return out;
    try {
      mkdirSync(lock); // atomic: one builder at a time
    } catch {
      await sleep(250);
      continue;
    }
    try {
      if (!existsSync(done)) {
        await buildClient(out);
        writeFileSync(done, '');
      }
      return out;
    } finally {
      rmSync(lock, { recursive: true, force: true }); // after a failed build the next caller tries again
    }
  }
}
