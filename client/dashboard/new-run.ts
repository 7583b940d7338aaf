/**
 * The new-run form: a preset, and the flat overrides of createRunSchema
 * (shared/api.ts) as an editable parameter panel filled with the preset's
 * values. Only the values changed from the preset are sent; the schema checks
 * them here first, then the server again.
 */
import { type CreateRunRequest, createRunSchema } from '../../shared/api.ts';
import { type EvolutionParams, PRESETS, PRESET_NAMES, type PresetName, evolutionParamsSchema, presetParams } from '../../shared/evolution.ts';
import { API_FIELDS, type ApiField, type ApiFieldName, type Row, SEED_RANGE, apiBounds, rowAt, valueAt, withApiFields } from '../../shared/run-params.ts';
import { WORLDS, WORLD_NAMES, type WorldName } from '../../shared/worlds.ts';
import { ApiError, createRun } from './api.ts';
import { h } from './dom.ts';
import type { RunDto } from '../../shared/api.ts';

interface Field {
  key: ApiFieldName;
  label: string;
  hint: string;
  group: ApiField['section'];
  /** The preset's value of this override. */
  value: (p: EvolutionParams) => number | string | null;
  options?: readonly string[];
  int?: boolean;
  /** Blank means null (no screening). */
  nullable?: boolean;
  /** A yes/no choice sent as a boolean. */
  boolean?: boolean;
  min?: number;
  max?: number;
}

/** The form's rows: the API's flat fields, with their parameter's label, help and bounds (shared/run-params.ts). */
export const FIELDS: readonly Field[] = API_FIELDS.map((f) => {
  const r: Row = rowAt(f.path)!;
  const b = apiBounds(f);
  const raw = (p: EvolutionParams) => valueAt(p, f.path) as number | string | boolean | null | undefined;
  return {
    key: f.field,
    label: r.label,
    hint: r.help,
    group: f.section,
    ...(r.type === 'boolean'
      ? { value: (p: EvolutionParams) => (raw(p) ? 'yes' : 'no'), options: ['no', 'yes'], boolean: true }
      : {
          // an optional choice left out means its first option (sim.engine: rapier), which the menu shows, so that it is no change
          value: (p: EvolutionParams) => (raw(p) ?? (r.options && r.optional ? r.options[0] : null)) as number | string | null,
          options: r.options,
        }),
    int: r.type === 'int',
    nullable: r.nullable,
    min: b.min ?? b.above,
    max: b.max,
  };
});

const GROUPS = { population: 'Population', simulation: 'Simulation', selection: 'Selection and operators' } as const;

const randomSeed = () => Math.floor(Math.random() * 1_000_000);

export function newRunForm(onCreated: (run: RunDto) => void): HTMLFormElement {
  const preset = h(
    'select',
    { name: 'preset', 'data-testid': 'preset-select' },
    ...PRESET_NAMES.map((p) => h('option', { value: p, selected: p === 'quick' }, p)),
  );
  const world = h(
    'select',
    { name: 'world', 'data-testid': 'world-select', title: 'the physical world the creatures are born into and scored in' },
    ...WORLD_NAMES.map((w) => h('option', { value: w, selected: w === 'metric' }, w)),
  );
  const description = h('p', { class: 'preset-description', 'data-testid': 'preset-description' });
  const seed = h('input', { type: 'number', name: 'seed', min: SEED_RANGE.min, max: SEED_RANGE.max, step: 1, 'data-testid': 'param-seed', value: randomSeed() });
  const error = h('p', { class: 'form-error', 'data-testid': 'new-run-error', role: 'alert', hidden: true });
  const submit = h('button', { type: 'submit', class: 'primary', 'data-testid': 'new-run-submit' }, 'Start run');
  const inputs = new Map<ApiFieldName, HTMLInputElement | HTMLSelectElement>();
  const rows = new Map<string, HTMLElement>();

  const fieldRow = (f: Field) => {
    let input: HTMLInputElement | HTMLSelectElement;
    if (f.options) {
      input = h('select', { name: f.key }, ...f.options.map((o) => h('option', { value: o }, o)));
    } else {
      input = h('input', { type: 'number', name: f.key, step: f.int ? 1 : 'any', min: f.min, max: f.max, placeholder: f.nullable ? 'none' : '' });
    }
    input.setAttribute('data-testid', `param-${f.key}`);
    input.addEventListener('input', () => markChanged(f));
    inputs.set(f.key, input);
    const row = h('label', { class: 'param', title: f.hint }, h('span', { class: 'param-name' }, f.label), input);
    rows.set(f.key, row);
    return row;
  };

  const presetValues = () => presetParams(preset.value as PresetName, {}, world.value as WorldName);
  const shown = (v: number | string | null) => (v === null ? '' : String(v));
  const markChanged = (f: Field) => {
    const row = rows.get(f.key)!;
    row.classList.toggle('changed', inputs.get(f.key)!.value !== shown(f.value(presetValues())));
    row.classList.remove('invalid');
  };
  const applyPreset = () => {
    const p = presetValues();
    for (const f of FIELDS) {
      inputs.get(f.key)!.value = shown(f.value(p));
      markChanged(f);
    }
    description.textContent = `${PRESETS[preset.value as PresetName].description}; in the ${world.value} world: ${WORLDS[world.value as WorldName].description}`;
  };
  preset.addEventListener('change', applyPreset);
  world.addEventListener('change', applyPreset);

  const groups = (Object.keys(GROUPS) as (keyof typeof GROUPS)[]).map((g) =>
    h('fieldset', { class: 'params' }, h('legend', {}, GROUPS[g]), ...FIELDS.filter((f) => f.group === g).map(fieldRow)),
  );
  const seedRow = h(
    'label',
    { class: 'param', title: 'the run depends only on its seed and parameters' },
    h('span', { class: 'param-name' }, 'seed'),
    seed,
    h('button', { type: 'button', class: 'small', title: 'another random seed', 'data-testid': 'new-seed', onclick: () => (seed.value = String(randomSeed())) }, '↻'),
  );
  rows.set('seed', seedRow);
  groups[0].append(seedRow);

  const form = h(
    'form',
    { class: 'new-run', 'data-testid': 'new-run-form', novalidate: true },
    h('h2', {}, 'New run'),
    h('label', { class: 'param preset' }, h('span', { class: 'param-name' }, 'preset'), preset),
    h('label', { class: 'param preset' }, h('span', { class: 'param-name' }, 'world'), world),
    description,
    h('details', { class: 'param-panel', 'data-testid': 'param-panel', open: true }, h('summary', {}, 'parameters'), ...groups),
    h('div', { class: 'form-actions' }, submit, h('button', { type: 'button', onclick: applyPreset, 'data-testid': 'reset-params' }, 'reset to preset')),
    error,
  );

  const showError = (message: string, field?: string) => {
    error.textContent = message;
    error.hidden = false;
    const row = field ? rows.get(field) : undefined;
    if (row) {
      row.classList.add('invalid');
      row.querySelector<HTMLElement>('input, select')?.focus();
    }
  };

  /** The request: the preset, the seed, and the fields changed from the preset's values. */
  const request = (): CreateRunRequest | null => {
    const p = presetValues();
    const body: Record<string, unknown> = { preset: preset.value };
    if (world.value !== 'metric') body.world = world.value;
    if (seed.value.trim() !== '') body.seed = Number(seed.value);
    for (const f of FIELDS) {
      const raw = inputs.get(f.key)!.value.trim();
      if (raw === shown(f.value(p))) continue;
      if (f.boolean) body[f.key] = raw === 'yes';
      else if (f.options) body[f.key] = raw;
      else if (raw === '' && f.nullable) body[f.key] = null;
      else if (raw === '') {
        showError(`${f.label}: a value is needed (the preset's is ${shown(f.value(p))})`, f.key);
        return null;
      } else body[f.key] = Number(raw);
    }
    const checked = createRunSchema.safeParse(body);
    if (!checked.success) {
      const i = checked.error.issues[0];
      const key = i.code === 'unrecognized_keys' ? i.keys[0] : String(i.path[0] ?? '');
      const label = FIELDS.find((f) => f.key === key)?.label ?? key;
      showError(`${label}: ${i.message.replace(/^Invalid input: /, '')}`, key);
      return null;
    }
    // the fields together with the preset's others, under the run's own rules (elite < population)
    const merged = evolutionParamsSchema.safeParse(withApiFields(p, checked.data));
    if (!merged.success) {
      const i = merged.error.issues[0];
      const field = FIELDS.find((f) => API_FIELDS.some((a) => a.field === f.key && a.path === i.path.join('.')));
      showError(`${field?.label ?? i.path.join('.')}: ${i.message}`, field?.key);
      return null;
    }
    return checked.data;
  };

  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    error.hidden = true;
    for (const row of rows.values()) row.classList.remove('invalid');
    const body = request();
    if (!body) return;
    submit.disabled = true;
    try {
      const run = await createRun(body);
      seed.value = String(randomSeed());
      onCreated(run);
    } catch (err) {
      const ae = err instanceof ApiError ? err : null;
      showError(ae ? ae.message : String(err), ae?.field);
    } finally {
      submit.disabled = false;
    }
  });

  applyPreset();
  return form;
}
