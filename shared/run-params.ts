/**
 * The one table of a run's parameters: for each, its type, bounds, default,
 * source and label. Everything else is derived from it: the zod schemas that
 * parse stored runs (shared/params.ts, shared/evolution.ts), their defaults,
 * the flat fields of POST /api/runs (shared/api.ts) and the dashboard's form,
 * the CLI's bounds, and the parameter lists of docs/api.md and
 * docs/parameters.md (tests/params-table.test.ts checks the docs).
 *
 * Sources: `paper` the paper's equations or experiments, `code` the authors'
 * source, `choice` ours (docs/PERFORMANCE.md has the measurements behind them).
 *
 * Bounds are what a stored run may hold: widening one is safe, narrowing one
 * could make an archived run unreadable. The key order is the stored order
 * (the archive and the gallery hold params as the schemas emit them).
 */
import { z } from 'zod';
import { LIMB_TYPES, type LimbType } from './genome.ts';

export const RAPIER_BUILDS = ['compat', 'simd-compat', 'deterministic-compat'] as const;
export type RapierBuild = (typeof RAPIER_BUILDS)[number];
export const FITNESS_VARIANTS = ['paper', 'authors-code'] as const;
export type FitnessVariant = (typeof FITNESS_VARIANTS)[number];
export const WORLD_NAMES = ['metric', 'authors', 'authors-ode'] as const;
export type WorldName = (typeof WORLD_NAMES)[number];
export const SELECTION_KINDS = ['sds', 'fixed-temperature'] as const;
export const RUN_STATUSES = ['running', 'paused', 'stopped', 'finished', 'failed'] as const;
export type RunStatus = (typeof RUN_STATUSES)[number];
/** A run's seed: what the API, the form and the CLI accept. */
export const SEED_RANGE = { min: 0, max: 2 ** 31 - 1 } as const;

export type Source = 'paper' | 'code' | 'choice';

/** Inclusive bounds, or exclusive below (`above`). */
export interface Bounds {
  readonly min?: number;
  readonly above?: number;
  readonly max?: number;
}

interface Info {
  readonly label: string;
  readonly help: string;
  readonly source: Source;
  /** May be absent in a stored run (runs archived before it existed read as before). */
  readonly optional?: boolean;
  /** null is a value (e.g. "no screening"). */
  readonly nullable?: boolean;
  readonly default?: unknown;
}

export type ParamType = 'number' | 'int' | 'boolean' | 'enum' | 'other';

export interface Param<S extends z.ZodType = z.ZodType> extends Info {
  readonly kind: 'param';
  readonly type: ParamType;
  readonly bounds: Bounds;
  readonly options?: readonly string[];
  readonly schema: S;
}

export interface Group<F extends Fields = Fields> {
  readonly kind: 'group';
  readonly fields: F;
}
export type Node = Param | Group;
export type Fields = { readonly [key: string]: Node };

type Flags = { optional?: boolean; nullable?: boolean };
type Wrapped<S extends z.ZodType, O> = O extends { optional: true }
  ? O extends { nullable: true }
    ? z.ZodOptional<z.ZodNullable<S>>
    : z.ZodOptional<S>
  : O extends { nullable: true }
    ? z.ZodNullable<S>
    : S;

function wrap<S extends z.ZodType, const O extends Flags>(s: S, o: O): Wrapped<S, O> {
  let t: z.ZodType = s;
  if (o.nullable) t = t.nullable();
  if (o.optional) t = t.optional();
  return t as Wrapped<S, O>;
}

/** A number schema within bounds (z.number() is finite in zod 4). */
export function numberSchema(b: Bounds, int = false): z.ZodNumber {
  let s = int ? z.number().int() : z.number();
  if (b.above !== undefined) s = s.gt(b.above);
  if (b.min !== undefined) s = s.min(b.min);
  if (b.max !== undefined) s = s.max(b.max);
  return s;
}

type NumOpts = Omit<Info, 'default'> & Bounds & { default?: number | null };

function num<const O extends NumOpts>(o: O): Param<Wrapped<z.ZodNumber, O>> {
  const bounds = { min: o.min, above: o.above, max: o.max };
  return { ...o, kind: 'param', type: 'number', bounds, schema: wrap(numberSchema(bounds), o) };
}
function int<const O extends NumOpts>(o: O): Param<Wrapped<z.ZodNumber, O>> {
  const bounds = { min: o.min, above: o.above, max: o.max };
  return { ...o, kind: 'param', type: 'int', bounds, schema: wrap(numberSchema(bounds, true), o) };
}
function bool<const O extends Omit<Info, 'default'> & { default?: boolean }>(o: O): Param<Wrapped<z.ZodBoolean, O>> {
  return { ...o, kind: 'param', type: 'boolean', bounds: {}, schema: wrap(z.boolean(), o) };
}
type EnumOf<T extends readonly string[]> = z.ZodEnum<{ [K in T[number]]: K }>;
function oneOf<const T extends readonly [string, ...string[]], const O extends Omit<Info, 'default'> & { default?: T[number] }>(
  options: T,
  o: O,
): Param<Wrapped<EnumOf<T>, O>> {
  return { ...o, kind: 'param', type: 'enum', bounds: {}, options, schema: wrap(z.enum(options) as unknown as EnumOf<T>, o) };
}
function other<S extends z.ZodType, const O extends Omit<Info, 'default'>>(schema: S, o: O): Param<Wrapped<S, O>> {
  return { ...o, kind: 'param', type: 'other', bounds: {}, schema: wrap(schema, o) };
}
function group<const F extends Fields>(fields: F): Group<F> {
  return { kind: 'group', fields };
}

const weight = (label: string, dflt: number) =>
  num({ min: 0, max: 1000, default: dflt, source: 'code', label, help: `relative weight of the ${label} operator (0: off)` });

/** A box-side range in metres, within what the quality checks accept. */
const sideRange = z
  .tuple([z.number().min(0.01).max(8), z.number().min(0.01).max(8)])
  .refine(([lo, hi]) => lo <= hi, { message: 'the smallest side must not exceed the largest' });
/** One range for every side, or one per side (x, y, z). */
const sizeLimit = z.union([sideRange, z.tuple([sideRange, sideRange, sideRange])]);
const sizeLimits = z.object(Object.fromEntries(LIMB_TYPES.map((t) => [t, sizeLimit])) as Record<LimbType, typeof sizeLimit>).strict();

export const SIM_PARAMS = group({
  // absent: Rapier, so that every run stored before ODE existed replays exactly
  engine: oneOf(['rapier', 'ode'], { optional: true, source: 'choice', label: 'physics engine', help: "'rapier' (absent means this), or 'ode': ODE 0.16.2, the authors' engine, in WebAssembly (npm run build:ode), with the authors' CFM 0.01, ERP 0.015 and contact mu 1 N, and its own contacts saying which boxes touch the ground; an ODE creature has a world of its own" }),
  rapierBuild: oneOf(RAPIER_BUILDS, { default: 'simd-compat', source: 'choice', label: 'Rapier build', help: 'which Rapier WASM package simulates (identical in Node and the browser)' }),
  // the stability test of docs/PERFORMANCE.md
  dt: num({ above: 0, max: 0.05, default: 1 / 100, source: 'choice', label: 'timestep (s)', help: 'physics timestep' }),
  solverIterations: int({ min: 1, max: 32, default: 4, source: 'choice', label: 'solver iterations', help: "Rapier solver iterations per step (Rapier's default)" }),
  gravity: num({ above: 0, max: 100, default: 9.8, source: 'code', label: 'gravity', help: 'gravitational acceleration, m/s²' }),
  friction: num({ min: 0, max: 10, default: 1.0, source: 'code', label: 'friction', help: 'friction coefficient of every collider' }),
  restitution: num({ min: 0, max: 1, optional: true, source: 'choice', label: 'restitution', help: "restitution of every collider; absent: Rapier's default, 0 (inelastic contacts)" }),
  density: num({ above: 0, max: 1e5, default: 1000, source: 'choice', label: 'density', help: 'box density, kg/m³' }),
  // 100 in the authors' code; the paper raised it
  maxMotorForce: num({ above: 0, max: 1e6, default: 100, source: 'code', label: 'max motor torque', help: 'hinge motor torque cap, N·m' }),
  motorGain: num({ above: 0, max: 1e7, default: 1000, source: 'choice', label: 'motor gain', help: "gain of Rapier's velocity motor: torque = gain · (target − ω), capped at maxMotorForce" }),
  brainUpdatesPerStep: int({ min: 1, max: 20, default: 6, source: 'paper', label: 'brain updates per step', help: 'network updates per physics step' }),
  accelScale: num({ above: 0, default: 5, source: 'code', label: 'accelerometer scale', help: 'accelerometers are squashed as tanh(a / accelScale)' }),
  proprioception: bool({ default: true, source: 'code', label: 'proprioception', help: "feed each joint's angle to the network" }),
  // the authors' code: 100 steps of 1 ms
  settleSeconds: num({ min: 0, max: 5, default: 0.1, source: 'code', label: 'settle (s)', help: 'seconds simulated before scoring starts' }),
  contactTolerance: num({ min: 0, max: 0.1, default: 0.005, source: 'choice', label: 'contact tolerance (m)', help: 'a limb whose lowest point is within this height counts as touching the ground' }),
  maxLinearSpeed: num({ above: 0, default: 50, source: 'choice', label: 'max linear speed', help: 'blow-up guard: a body faster than this (m/s) ends the evaluation with a flag' }),
  maxAngularSpeed: num({ above: 0, default: 200, source: 'choice', label: 'max angular speed', help: 'blow-up guard: a body spinning faster than this (rad/s) ends the evaluation with a flag' }),
  maxPenetration: num({ above: 0, default: 0.05, source: 'choice', label: 'max penetration (m)', help: 'penetration deeper than this, between limbs or into the ground, for longer than maxPenetrationSeconds ends the evaluation with a flag' }),
  maxPenetrationSeconds: num({ above: 0, default: 0.25, source: 'choice', label: 'max penetration time (s)', help: 'how long a penetration, a separated or a twisted hinge may last' }),
  // Solver failures (docs/PERFORMANCE.md); optional so that runs archived before these guards replay exactly.
  maxJointSeparation: num({ above: 0, optional: true, default: 0.1, source: 'choice', label: 'max joint separation (m)', help: 'a hinge whose anchors drift further apart than this for longer than maxPenetrationSeconds ends the evaluation flagged; absent: no check' }),
  maxJointTwist: num({ above: 0, max: 1, optional: true, default: 0.5, source: 'choice', label: 'max joint twist', help: 'a hinge bent off its axis (sine of half the off-axis angle above this) for longer than maxPenetrationSeconds ends the evaluation flagged; absent: no check' }),
  massLaw: oneOf(['density', 'authors'], { optional: true, source: 'code', label: 'mass law', help: "'density': density × volume (absent means this); 'authors': (l + w + h) / 3 kg whatever the volume, as the authors' code" }),
  contactNaturalFrequency: num({ above: 0, max: 1e4, optional: true, source: 'choice', label: 'contact natural frequency (Hz)', help: "Rapier's contact natural frequency: lower is softer; absent: Rapier's default (30 Hz)" }),
  dropHeight: num({ min: 0, max: 1, optional: true, source: 'code', label: 'drop height (m)', help: "the creature starts with its lowest point this high above the ground (the authors' code: 0.01); absent: 0" }),
});

export const FITNESS_PARAMS = group({
  variant: oneOf(FITNESS_VARIANTS, { default: 'paper', source: 'paper', label: 'fitness', help: "the paper's score, or the authors' code's" }),
  delta: num({ min: 0, max: 1, default: 0.2, source: 'paper', label: 'δ', help: 'head-height threshold T(z): counted while z ≥ (1 − δ)·z0' }),
  // T_g = baseSeconds + perGenerationSeconds · g [paper + code]
  baseSeconds: num({ above: 0, max: 600, default: 7.5, source: 'paper', label: 'evaluation (s)', help: 'simulated seconds per evaluation in generation 0 (later generations add more)' }),
  perGenerationSeconds: num({ min: 0, max: 60, default: 0.5, source: 'paper', label: 'evaluation growth (s)', help: 'seconds added to the evaluation each generation' }),
  // θ_g = theta0 · (1 − g/G)² + thetaFloor [paper; numbers code]
  theta0: num({ min: 0, default: 0.1, source: 'code', label: 'θ₀', help: 'θ_g = theta0 · (1 − g/G)² + thetaFloor' }),
  thetaFloor: num({ min: 0, default: 1e-6, source: 'code', label: 'θ floor', help: 'the floor of θ_g' }),
  plannedGenerations: int({ min: 1, max: 100000, default: 100, source: 'paper', label: 'planned generations', help: 'G of the θ schedule' }),
  mu0: num({ min: 0, default: 0.5, source: 'code', label: 'μ₀', help: 'μ_g = mu0 + muPerGeneration · g' }),
  muPerGeneration: num({ min: 0, default: 0.15, source: 'code', label: 'μ growth', help: 'what μ_g gains each generation' }),
  headDamageFactor: num({ min: 0, default: 10, source: 'paper', label: 'head damage factor', help: "the head's damage counts this many times" }),
  exemptLimbs: int({ min: 0, max: 18, default: 2, source: 'paper', label: 'exempt limbs', help: 'the most damaged LIMB limbs (the feet) left out of the damage' }),
  damageScale: num({ min: 0, default: 1e-4, source: 'code', label: 'damage scale', help: 'total damage scale' }),
  // off in the paper presets: leaning over and toppling scores under both printed and authors' fitness (docs/RESULTS.md)
  mustEndUpright: bool({ optional: true, source: 'choice', label: 'falls score 0', help: 'a creature whose head ends below the threshold scores 0 (our extension; off in the paper presets)' }),
  maxStepMotion: num({ above: 0, optional: true, source: 'code', label: 'max step motion (m)', help: 'a scored step counts only when the head moved less than this in it and is strictly above the threshold; absent: every step counts (the printed rule)' }),
  strictThreshold: bool({ optional: true, source: 'code', label: 'strict threshold', help: 'the head must be strictly above (1 − δ)·z0 to count; absent: at or above (the printed ≥)' }),
  // 'vertical' is the authors' loop as it is (MODEL.md §5); absent: 'all-axes', as runs stored before it existed
  authorsAngularDamage: oneOf(['all-axes', 'vertical'], { optional: true, source: 'code', label: "authors' angular damage", help: "'all-axes': every world axis with the world-frame inertia (absent means this); 'vertical': only the vertical spin with the body-frame I_zz" }),
  // off in the paper presets; issue 13 item 7
  footing: oneOf(['limbs', 'two-limbs', 'start-feet', 'one-foot', 'alternate'], { optional: true, source: 'choice', label: 'footing', help: "which ground contacts a scored step allows: 'limbs', none by a TORSO or HEAD box; 'two-limbs', that and at most two LIMB boxes; 'start-feet', only the feet: the two LIMB boxes whose lowest points are lowest at the end of the settle; 'one-foot', exactly one of those feet and nothing else; 'alternate', as 'one-foot', and the area is twice the lesser of the two feet's areas, each over the steps on that foot alone; a step that breaks the rule counts as if the head were below the threshold; absent: any" }),
  // off in the paper presets; issue 13 item 7, change 4
  headOnTop: bool({ optional: true, source: 'choice', label: 'head on top', help: "a scored step counts only while no box's centre is above the head's (the gait rules' highest box); one that breaks it counts as if the head were below the threshold" }),
  // off in the paper presets; issue 13 item 7, change 5
  capHeight: bool({ optional: true, source: 'choice', label: 'height capped at z0', help: 'the area weighs a counted step by min(z, z0) instead of z: a head raised above its starting height earns no more than one kept there' }),
  // off in the paper presets; issue 13 item 7, change 8
  mustEndOnFeet: bool({ optional: true, source: 'choice', label: 'ends on its feet', help: 'a creature whose TORSO or HEAD box touches the ground at the end scores 0, flagged fell (what mustEndUpright misses: a torso resting on the ground with the head still above the threshold)' }),
  // off in the paper presets; issue 13 item 7, change 17
  endsOffFeet: bool({ optional: true, source: 'choice', label: 'ends off its feet', help: "the evaluation ends at the first step on which any box but the two start-feet touches the ground (needs footing 'start-feet', 'one-foot' or 'alternate'): the score is what it was then, and the end rules judge that moment" }),
  // off in the paper presets; issue 13 item 7, change 19
  timeOnFeet: bool({ optional: true, source: 'choice', label: 'weighs its time on feet', help: 'a creature that leaves its feet (endsOffFeet, which it needs) scores its score times the share of its scheduled scored steps that came before: a fall at half time keeps half; one that keeps its feet to the end keeps all' }),
});

export const EVOLUTION_PARAMS = group({
  population: int({ min: 2, max: 100_000, default: 1000, source: 'paper', label: 'population', help: 'creatures per generation' }),
  elite: int({ min: 0, max: 100_000, default: 25, source: 'paper', label: 'elite', help: 'best creatures copied unchanged into the next generation (fewer than population)' }),
  generations: int({ min: 1, max: 100_000, default: 100, source: 'paper', label: 'generations', help: 'generations bred after generation 0' }),
  minScore: num({ nullable: true, default: null, source: 'paper', label: 'screening f_min', help: 'generation 0 keeps drawing random creatures until population of them score at least f_min; null (blank): no screening' }),
  maxScreeningTries: int({ min: 1, max: 100_000_000, default: 2_000_000, source: 'choice', label: 'screening tries', help: 'safety cap on generation-0 tries' }),
  // off by default: it wrongly rejects 3–9% of creatures that would pass (docs/PERFORMANCE.md)
  screeningEarlyStopSeconds: num({ above: 0, max: 600, nullable: true, default: null, source: 'choice', label: 'screening early stop (s)', help: 'screening only: stop a try once its head has stayed below the threshold this long with its score under f_min; null: off' }),
  // the paper tuned T₀ by trial and error
  selection: group({
    kind: oneOf(SELECTION_KINDS, { default: 'sds', source: 'choice', label: 'selection', help: 'Boltzmann temperature: SDS schedule or fixed' }),
    t0: num({ above: 0, default: 1, source: 'choice', label: 'T₀', help: 'initial temperature' }),
    c: num({ min: 0, default: 0.2, source: 'choice', label: 'c', help: 'SDS cooling coefficient' }),
  }),
  // the authors' code: uniform over four, grafting off
  operators: group({
    crossover: weight('crossover', 1),
    picking: weight('picking', 1),
    'mutate-a': weight('mutate-a', 1),
    'mutate-b': weight('mutate-b', 1),
    grafting: { ...weight('grafting', 0), label: 'grafting weight' },
  }),
  mutation: group({
    geneRate: num({ min: 0, max: 1, default: 0.5, source: 'choice', label: 'gene rate', help: 'chance that each gene is perturbed by a mutation' }),
    fieldRate: num({ min: 0, max: 1, default: 0.25, source: 'choice', label: 'field rate', help: 'chance of each kind of change within a perturbed gene' }),
    sizeStep: num({ min: 0, max: 2, default: 0.2, source: 'choice', label: 'size step', help: 'relative size change of a mutation' }),
    angleStep: num({ min: 0, max: Math.PI, default: 0.4, source: 'choice', label: 'angle step (rad)', help: 'angle change of a mutation' }),
    weightStep: num({ min: 0, max: 10, default: 0.5, source: 'choice', label: 'weight step', help: 'weight and threshold change of a mutation' }),
    geneCountRate: num({ min: 0, max: 1, default: 0.1, source: 'choice', label: 'gene count rate', help: 'chance that a mutation adds or removes a gene (within the genome size limits)' }),
    lightScale: num({ min: 0, max: 1, default: 0.25, source: 'choice', label: 'light mutation scale', help: 'the light mutation of every child: one field, this fraction of the steps above' }),
    // its default is the world's priors (sizeLimitsFromPriors in shared/operators.ts)
    sizeLimits: other(sizeLimits, { optional: true, source: 'choice', label: 'size limits (m)', help: "per type (HEAD, TORSO, LIMB), the range of every box side under mutation ([lo, hi], or one per side x, y, z); absent: 0.01–3 m, as runs stored before it existed" }),
  }),
  qualityRetries: int({ min: 1, max: 1000, default: 10, source: 'code', label: 'quality retries', help: 'a child that fails the quality checks is bred again from the same parents this many times, then from new parents' }),
  sim: SIM_PARAMS,
  fitness: FITNESS_PARAMS,
  world: oneOf(WORLD_NAMES, { optional: true, source: 'choice', label: 'world', help: 'whose world the creatures are born into: its genome priors (its physics and scoring are written out in sim and fitness); absent: metric' }),
});

// ---- derived: schemas and defaults ----

type SchemaOf<N> = N extends Param<infer S> ? S : N extends Group<infer F> ? z.ZodObject<{ -readonly [K in keyof F]: SchemaOf<F[K]> }, z.core.$strict> : never;

/** The strict object schema of a group, in the table's key order. */
export function schemaOf<F extends Fields>(g: Group<F>): SchemaOf<Group<F>> {
  const shape = Object.fromEntries(Object.entries(g.fields).map(([k, n]) => [k, n.kind === 'param' ? n.schema : schemaOf(n)]));
  return z.object(shape).strict() as SchemaOf<Group<F>>;
}

/** The defaults of a group: every parameter that has one (a required one without one is a mistake in the table). */
export function defaultsOf<F extends Fields>(g: Group<F>, path = ''): Record<string, unknown> {
  const out: Record<string, unknown> = {};
  for (const [k, n] of Object.entries(g.fields)) {
    if (n.kind === 'group') out[k] = defaultsOf(n, `${path}${k}.`);
    else if (n.default !== undefined) out[k] = n.default;
    else if (!n.optional && n.type !== 'other') throw new Error(`run parameter ${path}${k} has no default`);
  }
  return out;
}

export interface Row extends Param {
  /** Dotted, as `--set` takes it: `sim.dt`. */
  readonly path: string;
}

/** Every parameter, in the table's order. */
export function rows(g: Group = EVOLUTION_PARAMS, prefix = ''): Row[] {
  return Object.entries(g.fields).flatMap(([k, n]) => (n.kind === 'group' ? rows(n, `${prefix}${k}.`) : [{ ...n, path: `${prefix}${k}` }]));
}

export function rowAt(path: string): Row | undefined {
  return rows().find((r) => r.path === path);
}

/** The value at a dotted path of a parameter object. */
export function valueAt(params: unknown, path: string): unknown {
  let v = params;
  for (const k of path.split('.')) v = v !== null && typeof v === 'object' ? (v as Record<string, unknown>)[k] : undefined;
  return v;
}

// ---- derived: the flat fields of POST /api/runs and the dashboard's form ----

type Paths<F extends Fields, P extends string = ''> = {
  [K in keyof F & string]: F[K] extends Group<infer G> ? Paths<G, `${P}${K}.`> : `${P}${K}`;
}[keyof F & string];
export type ParamPath = Paths<(typeof EVOLUTION_PARAMS)['fields']>;
type NodeAt<F extends Fields, P extends string> = P extends `${infer H}.${infer R}`
  ? F[H] extends Group<infer G>
    ? NodeAt<G, R>
    : never
  : F[P];
type SchemaAt<P extends string> = SchemaOf<NodeAt<(typeof EVOLUTION_PARAMS)['fields'], P>>;

export interface ApiField {
  /** The flat request field. */
  readonly field: string;
  readonly path: ParamPath;
  /** Its section of the dashboard's form. */
  readonly section: 'population' | 'simulation' | 'selection';
  /**
   * What one request may ask, tighter than what a stored run may hold, so that
   * a request cannot occupy the machine for days: more creatures, longer
   * evaluations or finer steps (population × generations is capped too).
   */
  readonly cost?: Bounds;
}

/** The run parameters POST /api/runs takes as flat fields, in the form's order. */
export const API_FIELDS = [
  { field: 'population', path: 'population', section: 'population', cost: { max: 5000 } },
  { field: 'generations', path: 'generations', section: 'population', cost: { max: 1000 } },
  { field: 'elite', path: 'elite', section: 'population' },
  { field: 'minScore', path: 'minScore', section: 'population' },
  { field: 'baseSeconds', path: 'fitness.baseSeconds', section: 'simulation', cost: { max: 120 } },
  { field: 'dt', path: 'sim.dt', section: 'simulation', cost: { min: 1 / 1000 } },
  { field: 'maxMotorForce', path: 'sim.maxMotorForce', section: 'simulation' },
  { field: 'engine', path: 'sim.engine', section: 'simulation' },
  { field: 'rapierBuild', path: 'sim.rapierBuild', section: 'simulation' },
  { field: 'fitnessVariant', path: 'fitness.variant', section: 'simulation' },
  { field: 'mustEndUpright', path: 'fitness.mustEndUpright', section: 'simulation' },
  { field: 'selection', path: 'selection.kind', section: 'selection' },
  { field: 't0', path: 'selection.t0', section: 'selection' },
  { field: 'c', path: 'selection.c', section: 'selection' },
  { field: 'grafting', path: 'operators.grafting', section: 'selection' },
] as const satisfies readonly ApiField[];
export type ApiFieldName = (typeof API_FIELDS)[number]['field'];

/** A request field's bounds: the parameter's, tightened by its cost cap. */
export function apiBounds(f: ApiField): Bounds {
  const b = rowAt(f.path)!.bounds;
  const c = f.cost ?? {};
  return { min: c.min ?? b.min, above: c.min !== undefined ? undefined : b.above, max: c.max ?? b.max };
}

type Unwrapped<S> = S extends z.ZodOptional<infer T> ? T : S;
type ApiShape = { [F in (typeof API_FIELDS)[number] as F['field']]: z.ZodOptional<Unwrapped<SchemaAt<F['path']>>> };

/** The request schema of each flat field: the parameter's own, within its cost bounds, and always optional. */
export function apiShape(): ApiShape {
  const shape: Record<string, z.ZodType> = {};
  for (const f of API_FIELDS) {
    const r = rowAt(f.path)!;
    let s: z.ZodType = r.type === 'number' || r.type === 'int' ? numberSchema(apiBounds(f), r.type === 'int') : r.schema;
    if (s instanceof z.ZodOptional) s = s.unwrap() as z.ZodType;
    if (r.nullable && !(s instanceof z.ZodNullable)) s = s.nullable();
    shape[f.field] = s.optional();
  }
  return shape as ApiShape;
}

/**
 * A run's parameters with the flat request fields given written in at their
 * paths (the rest is `base`'s, unchanged). The caller validates the result.
 */
export function withApiFields<P extends object>(base: P, fields: Partial<Record<ApiFieldName, unknown>>): P {
  const out = structuredClone(base) as Record<string, unknown>;
  for (const f of API_FIELDS) {
    const v = fields[f.field];
    if (v === undefined) continue;
    const keys = f.path.split('.');
    let node = out;
    for (const k of keys.slice(0, -1)) node = node[k] as Record<string, unknown>;
    node[keys.at(-1)!] = v;
  }
  return out as P;
}

/** Bounds as an interval: `(0, 0.05]`, `[2, 100000]`, `[0, ∞)`. */
export function formatInterval(b: Bounds): string {
  const lo = b.above ?? b.min;
  const open = b.above !== undefined || lo === undefined;
  return `${open ? '(' : '['}${lo ?? '−∞'}, ${b.max ?? '∞'}${b.max === undefined ? ')' : ']'}`;
}

/** The bounds of a parameter by path (it must be one of the table's). */
export function boundsOf(path: ParamPath): Bounds {
  return rowAt(path)!.bounds;
}
