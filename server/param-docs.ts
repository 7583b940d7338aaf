/**
 * The docs' parameter lists, written from the table of shared/run-params.ts:
 * the flat fields of POST /api/runs (docs/api.md) and every run parameter
 * (docs/parameters.md). tests/params-table.test.ts checks the docs hold
 * exactly this text; `UPDATE_DOCS=1 npx vitest run tests/params-table.test.ts`
 * rewrites them.
 */
import { DEFAULT_EVOLUTION, PRESET_NAMES } from '../shared/evolution.ts';
import { API_FIELDS, type Bounds, type Row, SEED_RANGE, WORLD_NAMES, apiBounds, rowAt, rows, valueAt } from '../shared/run-params.ts';

const SUPERSCRIPT: Record<string, string> = { '-': '⁻', '0': '⁰', '1': '¹', '2': '²', '3': '³', '4': '⁴', '5': '⁵', '6': '⁶', '7': '⁷', '8': '⁸', '9': '⁹' };

/** 100000 → 10⁵, 1e-6 → 10⁻⁶, Math.PI → π, 2000000 → 2,000,000. */
export function formatNumber(n: number): string {
  if (n === Math.PI) return 'π';
  const k = Math.log10(Math.abs(n));
  if (n > 0 && Number.isInteger(k) && (k >= 4 || k <= -4)) return `10${String(k).replace(/./g, (c) => SUPERSCRIPT[c])}`;
  if (n === SEED_RANGE.max) return '2³¹−1';
  return Number.isInteger(n) && Math.abs(n) >= 10000 ? n.toLocaleString('en') : String(n);
}

const code = (s: string) => `\`${s}\``;

function rangeText(type: string, b: Bounds): string {
  const lo = b.min ?? b.above;
  if (b.above !== undefined) return b.max === undefined ? `${type} > ${formatNumber(b.above)}` : `${type} > ${formatNumber(b.above)}, ≤ ${formatNumber(b.max)}`;
  if (lo !== undefined && b.max !== undefined) return `${type} ${formatNumber(lo)} … ${formatNumber(b.max)}`;
  if (lo !== undefined) return `${type} ≥ ${formatNumber(lo)}`;
  if (b.max !== undefined) return `${type} ≤ ${formatNumber(b.max)}`;
  return type;
}

/** A parameter's type and bounds in words: `int 2 … 5000`, `number > 0, ≤ 0.05, or null`, `` `a` \| `b` ``. */
export function typeText(r: Row, b: Bounds = r.bounds): string {
  let t: string;
  if (r.type === 'enum') t = r.options!.map(code).join(' \\| ');
  else if (r.type === 'boolean') t = 'boolean';
  else if (r.type === 'other') t = 'object';
  else t = rangeText(r.type, b);
  return r.nullable ? `${t}, or null` : t;
}

const cell = (s: string) => s.replace(/\|/g, '\\|');

/** The table of POST /api/runs fields in docs/api.md. */
export function apiFieldsMarkdown(): string {
  const lines = [
    '| field | type, bounds | sets |',
    '|---|---|---|',
    `| ${code('preset')} | ${PRESET_NAMES.map(code).join(' \\| ')} | the base parameters (${code('PRESETS')}) |`,
    `| ${code('world')} | ${WORLD_NAMES.map(code).join(' \\| ')} (default ${code('metric')}) | the world (${code('shared/worlds.ts')}): its genome priors, physics and scoring rules, and, for the paper presets, the paper's printed f_min |`,
    `| ${code('seed')} | int ${formatNumber(SEED_RANGE.min)} … ${formatNumber(SEED_RANGE.max)} (default 1) | |`,
  ];
  for (const f of API_FIELDS) {
    const r = rowAt(f.path)!;
    lines.push(`| ${code(f.field)} | ${typeText(r, apiBounds(f))} | ${code(f.path)}: ${cell(r.help)} |`);
  }
  return lines.join('\n');
}

function defaultText(r: Row): string {
  const v = valueAt(DEFAULT_EVOLUTION, r.path);
  if (r.path === 'mutation.sizeLimits') return "the world's priors";
  if (v === undefined) return 'absent';
  if (typeof v === 'number') return formatNumber(v);
  return code(JSON.stringify(v).replace(/^"|"$/g, ''));
}

/** docs/parameters.md's table: every run parameter. */
export function parametersMarkdown(): string {
  const lines = ['| path | type, bounds | default | source | what |', '|---|---|---|---|---|'];
  for (const r of rows()) {
    const type = r.optional ? `${typeText(r)}, optional` : typeText(r);
    lines.push(`| ${code(r.path)} | ${type} | ${defaultText(r)} | ${r.source} | **${cell(r.label)}**: ${cell(r.help)} |`);
  }
  return lines.join('\n');
}

export const GENERATED_START = '<!-- generated from shared/run-params.ts (tests/params-table.test.ts): edit the table, not this -->';
export const GENERATED_END = '<!-- end of generated text -->';

/** `doc` with the text between the markers (by default those of the parameter tables) replaced by `body`. */
export function withGenerated(doc: string, body: string, start = GENERATED_START, end = GENERATED_END): string {
  const a = doc.indexOf(start);
  const b = doc.indexOf(end);
  if (a < 0 || b < a) throw new Error(`the document has no generated section between "${start}" and "${end}"`);
  return `${doc.slice(0, a + start.length)}\n${body}\n${doc.slice(b)}`;
}
