/**
 * Creatures as the API shows them: looked up by id, summarised for lists,
 * and complete with what the viewer needs to replay one exactly.
 */
import { type Archive, type CreatureRecord, type CreatureSummary, creatureFields } from './archive.ts';
import { DomainError } from './errors.ts';
import type { CreatureGait, GaitService } from './gait-service.ts';
import type { CreatureQuery } from '../shared/api.ts';
import { evaluationParamsFor } from '../shared/evolution.ts';
import type { EvaluationParams } from '../shared/params.ts';

/** The creature as archived; a 'not-found' DomainError naming `id` when there is none. */
export function creatureOf(archive: Archive, id: number): CreatureRecord {
  const c = archive.getCreature(id);
  if (!c) throw new DomainError('not-found', `no creature with id ${id}`, 'id');
  return c;
}

/** A list row: no genome. */
export function creatureSummaryView(c: CreatureSummary) {
  return { id: c.id, runId: c.runId, ...creatureFields(c), parentA: c.parentA, parentB: c.parentB };
}

/** A page of a run's creatures (100 unless the query says). */
export function creatureSummaries(archive: Archive, runId: number, q: CreatureQuery) {
  return archive.queryCreatureSummaries(runId, { ...q, limit: q.limit ?? 100 }).map((c) => creatureSummaryView(c));
}

/** The parameters the creature was scored with: its run's, at its generation. */
export function evaluationOf(archive: Archive, c: CreatureRecord): EvaluationParams {
  return evaluationParamsFor(archive.getRun(c.runId)!.params, c.generation);
}

/** Everything about the creature, with what the viewer needs to replay it exactly. */
export function creatureView(archive: Archive, c: CreatureRecord) {
  return { ...creatureSummaryView(c), genome: c.genome, evaluation: evaluationOf(archive, c) };
}

/** Its gait class (computed on first request, then cached: server/gait-service.ts). */
export function gaitOf(archive: Archive, gaits: GaitService, c: CreatureRecord): Promise<CreatureGait> {
  return gaits.gaitOf(c, evaluationOf(archive, c));
}
