/**
 * The table of run parameters (shared/run-params.ts) and what is derived from
 * it: the schemas keep reading every stored run, the defaults are valid, the
 * API's flat fields map onto their paths, and the docs list what the table says.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { createRunSchema } from '../shared/api.ts';
import { DEFAULT_EVOLUTION, PRESET_NAMES, evolutionParamsSchema, presetParams } from '../shared/evolution.ts';
import { API_FIELDS, apiBounds, rowAt, rows, valueAt, withApiFields } from '../shared/run-params.ts';
import { WORLD_NAMES } from '../shared/worlds.ts';
import { GENERATED_END, GENERATED_START, apiFieldsMarkdown, parametersMarkdown, withGenerated } from '../server/param-docs.ts';

const root = new URL('../', import.meta.url);

describe('the table of run parameters', () => {
  it('gives every required parameter a default its own schema accepts, and the defaults make a valid run', () => {
    for (const r of rows()) {
      const d = valueAt(DEFAULT_EVOLUTION, r.path);
      if (d !== undefined) expect(r.schema.safeParse(d).success, r.path).toBe(true);
      else expect(r.optional, r.path).toBe(true);
      expect(r.label, r.path).not.toBe('');
      expect(['paper', 'code', 'choice']).toContain(r.source);
    }
    expect(evolutionParamsSchema.parse(DEFAULT_EVOLUTION)).toEqual(DEFAULT_EVOLUTION);
  });

  it('emits stored parameters unchanged, in their stored key order (the shipped gallery and every preset in every world)', () => {
    const gallery = JSON.parse(gunzipSync(readFileSync(new URL('public/gallery.json.gz', root))).toString()) as { runs: { params: unknown }[] };
    const all = [...gallery.runs.map((r) => r.params), ...PRESET_NAMES.flatMap((p) => WORLD_NAMES.map((w) => presetParams(p, {}, w)))];
    for (const p of all) expect(JSON.stringify(evolutionParamsSchema.parse(p))).toBe(JSON.stringify(p));
  });

  it("maps each API field onto its parameter, within the parameter's bounds", () => {
    const base = presetParams('paper-b');
    for (const f of API_FIELDS) {
      const r = rowAt(f.path)!;
      const b = apiBounds(f);
      // a cost cap only tightens what a stored run may hold
      if (r.bounds.max !== undefined) expect(b.max! <= r.bounds.max, f.field).toBe(true);
      const lo = r.bounds.min ?? r.bounds.above;
      if (lo !== undefined) expect((b.min ?? b.above)! >= lo, f.field).toBe(true);
      const value = r.type === 'enum' ? r.options!.at(-1) : r.type === 'boolean' ? true : (b.max ?? (b.min ?? b.above ?? 0) + 1);
      const req = createRunSchema.parse({ preset: 'paper-b', [f.field]: value });
      expect(valueAt(withApiFields(base, req), f.path), f.field).toEqual(value);
    }
    expect(createRunSchema.safeParse({ preset: 'quick', dt: 0.05 }).success).toBe(true); // the stored bound, wider than the old 1/30
    expect(createRunSchema.safeParse({ preset: 'quick', dt: 0.0009 }).success).toBe(false); // below the cost cap
  });
});

describe('the docs list the parameters as the table declares them', () => {
  // UPDATE_DOCS=1 rewrites the generated sections instead of comparing them
  for (const [file, body] of [
    ['docs/api.md', apiFieldsMarkdown],
    ['docs/parameters.md', parametersMarkdown],
  ] as const) {
    it(file, () => {
      const url = new URL(file, root);
      const doc = readFileSync(url, 'utf8');
      expect(doc).toContain(GENERATED_START);
      expect(doc).toContain(GENERATED_END);
      const want = withGenerated(doc, body());
      if (process.env.UPDATE_DOCS) writeFileSync(url, want);
      else expect(doc, `${file} is not what shared/run-params.ts says: UPDATE_DOCS=1 npx vitest run tests/params-table.test.ts`).toBe(want);
    });
  }
});
