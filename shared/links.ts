/**
 * Shareable links. An archived creature is /c/RUN_ID/CREATURE_ID; a
 * self-contained link carries the genome and the evaluation parameters in
 * the URL fragment (viewer.html#v=1&c=...), so it replays anywhere, even
 * from a static copy of the built client.
 */
import { z } from 'zod';
import { type Genome, genomeSchema } from './genome.ts';
import { type EvaluationParams, evaluationParamsSchema, scheduleFor } from './params.ts';

export const LINK_VERSION = 1;

const B64 = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';

export function base64url(bytes: Uint8Array): string {
  let out = '';
  for (let i = 0; i < bytes.length; i += 3) {
    const n = (bytes[i] << 16) | ((bytes[i + 1] ?? 0) << 8) | (bytes[i + 2] ?? 0);
    out += B64[(n >> 18) & 63] + B64[(n >> 12) & 63];
    if (i + 1 < bytes.length) out += B64[(n >> 6) & 63];
    if (i + 2 < bytes.length) out += B64[n & 63];
  }
  return out;
}

export function fromBase64url(s: string): Uint8Array {
  if (!/^[A-Za-z0-9_-]*$/.test(s) || s.length % 4 === 1) throw new LinkError('the link data is not valid base64url');
  const out: number[] = [];
  for (let i = 0; i < s.length; i += 4) {
    const c = [0, 1, 2, 3].map((k) => (i + k < s.length ? B64.indexOf(s[i + k]) : 0));
    const n = (c[0] << 18) | (c[1] << 12) | (c[2] << 6) | c[3];
    out.push((n >> 16) & 255);
    if (i + 2 < s.length) out.push((n >> 8) & 255);
    if (i + 3 < s.length) out.push(n & 255);
  }
  return new Uint8Array(out);
}

export class LinkError extends Error {
  override name = 'LinkError';
}

const payloadSchema = z
  .object({ genome: genomeSchema, evaluation: evaluationParamsSchema, title: z.string().max(200).optional(), score: z.number().optional() })
  .strict();
export type LinkPayload = { genome: Genome; evaluation: EvaluationParams; title?: string; score?: number };

/**
 * What a link may ask a viewer to replay. A link comes from anyone, and its
 * evaluation parameters set the replay's cost: the steps (seconds / dt) are
 * simulated and recorded in the tab (about 30 bytes a step), so an absurd dt or
 * generation would hang or crash it. The longest preset evaluation (paper-a's
 * generation 100: 57.5 s) is 57,500 steps even at 1 ms; these bounds leave
 * room for much longer runs.
 */
export const LINK_MIN_DT = 1e-4;
export const LINK_MAX_STEPS = 1_000_000;

/** Why a link's evaluation is beyond what a viewer replays, or null when it is within bounds. */
export function linkReplayProblem(e: EvaluationParams): string | null {
  const dt = e.sim.dt;
  if (dt < LINK_MIN_DT) return `its time step dt ${dt} s is below ${LINK_MIN_DT} s, the smallest a viewer replays`;
  const seconds = scheduleFor(e.fitness, e.generation).seconds;
  const steps = Math.round(seconds / dt);
  if (steps > LINK_MAX_STEPS) {
    const n = (x: number) => x.toLocaleString('en', { maximumFractionDigits: 3 });
    return (
      `it asks for a replay of ${n(steps)} steps (${n(seconds)} s at generation ${e.generation}, dt ${dt} s); ` +
      `a viewer replays at most ${n(LINK_MAX_STEPS)} steps`
    );
  }
  return null;
}

/** The fragment (without '#') of a self-contained link. */
export function encodeLinkFragment(p: LinkPayload): string {
  return `v=${LINK_VERSION}&c=${base64url(new TextEncoder().encode(JSON.stringify(p)))}`;
}

/** Parses a fragment ('#' optional) or throws LinkError saying what is wrong. */
export function decodeLinkFragment(fragment: string): LinkPayload {
  const params = new URLSearchParams(fragment.replace(/^#/, ''));
  const v = params.get('v');
  if (v === null) throw new LinkError('the link has no version (v=)');
  if (v !== String(LINK_VERSION)) throw new LinkError(`the link has version ${v}; this viewer reads version ${LINK_VERSION}`);
  const c = params.get('c');
  if (!c) throw new LinkError('the link carries no creature (c=)');
  let data: unknown;
  try {
    data = JSON.parse(new TextDecoder('utf-8', { fatal: true }).decode(fromBase64url(c)));
  } catch (e) {
    throw new LinkError(e instanceof LinkError ? e.message : 'the link data is not valid JSON');
  }
  const r = payloadSchema.safeParse(data);
  if (!r.success) {
    const i = r.error.issues[0];
    throw new LinkError(`the link's creature is invalid: ${i.path.join('.') || '(root)'}: ${i.message}`);
  }
  const problem = linkReplayProblem(r.data.evaluation as EvaluationParams);
  if (problem) throw new LinkError(`the link's creature cannot be replayed here: ${problem}`);
  return r.data as LinkPayload;
}

export const archivedCreaturePath = (runId: number, creatureId: number) => `/c/${runId}/${creatureId}`;
