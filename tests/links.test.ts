import { describe, expect, it } from 'vitest';
import { LINK_MAX_STEPS, base64url, decodeLinkFragment, encodeLinkFragment, fromBase64url } from '../shared/links.ts';
import { presetParams, evaluationParamsFor } from '../shared/evolution.ts';
import { evaluationParams } from '../shared/params.ts';
import { quadruped } from './helpers/genomes.ts';

describe('self-contained links', () => {
  it('round-trip a genome and its evaluation parameters exactly', () => {
    const p = { genome: quadruped(), evaluation: evaluationParams({ generation: 3 }), title: 'walker ü', score: 1.25 };
    const frag = encodeLinkFragment(p);
    expect(frag).toMatch(/^v=1&c=[A-Za-z0-9_-]+$/);
    expect(decodeLinkFragment('#' + frag)).toEqual(p);
  });

  it('base64url round-trips every length', () => {
    for (let n = 0; n < 20; n++) {
      const b = Uint8Array.from({ length: n }, (_, i) => (i * 97 + n) & 255);
      expect(fromBase64url(base64url(b))).toEqual(b);
    }
  });

  const bad: [string, RegExp][] = [
    ['', /no version/],
    ['v=2&c=abc', /version 2/],
    ['v=1', /no creature/],
    ['v=1&c=!!!', /base64url/],
    ['v=1&c=' + base64url(new TextEncoder().encode('{not json')), /not valid JSON/],
    ['v=1&c=' + base64url(new TextEncoder().encode(JSON.stringify({ genome: { version: 1, genes: [] }, evaluation: evaluationParams() }))), /genome\.genes/],
    ['v=1&c=' + base64url(new TextEncoder().encode(JSON.stringify({ genome: quadruped(), evaluation: { sim: {} } }))), /evaluation/],
  ];
  // Replays a link may not ask for: each once crashed or froze the viewer's tab.
  const link = (sim: object, fitness: object, generation: number) =>
    encodeLinkFragment({ genome: quadruped(), evaluation: evaluationParams({ sim, fitness, generation }) });
  bad.push(
    [link({ dt: 1e-6 }, {}, 0), /cannot be replayed here: its time step dt 0\.000001 s is below 0\.0001 s/],
    [link({}, { perGenerationSeconds: 60 }, 100_000), /cannot be replayed here: it asks for a replay of 600,000,750 steps \(6,000,007\.5 s at generation 100000, dt 0\.01 s\); a viewer replays at most 1,000,000 steps/],
    [link({ dt: 1e-4 }, { baseSeconds: 100.01 }, 0), /at most 1,000,000 steps/],
  );

  it('accept every replay up to the bounds, the longest preset evaluations among them', () => {
    const longest = (['metric', 'authors'] as const).map((w) => evaluationParamsFor(presetParams('paper-a', {}, w), 100));
    // paper-a's generation 100 is 57.5 s: 57,500 steps even at 1 ms, far below the bound
    for (const e of longest) expect((e.fitness.baseSeconds + 100 * e.fitness.perGenerationSeconds) / 1e-3).toBeLessThan(LINK_MAX_STEPS / 10);
    for (const evaluation of [...longest, evaluationParams({ sim: { dt: 1e-4 }, fitness: { baseSeconds: LINK_MAX_STEPS * 1e-4 } })]) {
      const p = { genome: quadruped(), evaluation };
      expect(decodeLinkFragment(encodeLinkFragment(p))).toEqual(p);
    }
  });

  for (const [frag, msg] of bad) {
    it(`rejects "${frag.slice(0, 24)}…" with a clear message`, () => {
      expect(() => decodeLinkFragment(frag)).toThrow(msg);
    });
  }
});
