import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: {
    include: ['tests/**/*.test.ts'],
    globalSetup: ['tests/helpers/client-setup.ts'],
    testTimeout: 120_000,
    hookTimeout: 120_000,
    pool: 'forks',
    // expect.poll waits for the browser pages; 1 s (vitest's default) is too short on a loaded machine
    expect: { poll: { timeout: 30_000, interval: 50 } },
  },
});
