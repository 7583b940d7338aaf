/**
 * vitest globalSetup: a fresh folder per `vitest run` where the browser tests
 * share one client build (tests/helpers/client-build.ts), removed at the end.
 * Nothing is built here, so a run without browser tests pays nothing.
 */
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { TestProject } from 'vitest/node';

declare module 'vitest' {
  export interface ProvidedContext {
    clientBuildRoot: string;
  }
}

export default function setup(project: TestProject): () => void {
  const root = mkdtempSync(join(tmpdir(), 'upright-test-client-'));
  project.provide('clientBuildRoot', root);
  return () => rmSync(root, { recursive: true, force: true });
}
