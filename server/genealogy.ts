/**
 * The genealogy of an archived run (shared/genealogy.ts's Pedigree over the
 * archive's light pedigree rows): contributions of ancestors with their
 * scores, the pedigree graph, convergence of the best creatures, and the
 * phylogeny export. Building a Pedigree reads every creature of the run, so
 * one is kept per run (the last 8 runs asked for) and rebuilt only when the
 * run has gained creatures.
 */
import type { Archive, CreatureRecord } from './archive.ts';
import { type Measure, Pedigree, alifeCsv } from '../shared/genealogy.ts';

const CACHED_RUNS = 8;

export class Genealogy {
  private readonly cache = new Map<number, { count: number; pedigree: Pedigree }>();

  constructor(private readonly archive: Archive) {}

  private pedigreeOf(runId: number): Pedigree {
    const count = this.archive.countCreatures(runId);
    const hit = this.cache.get(runId);
    if (hit && hit.count === count) return hit.pedigree;
    const pedigree = new Pedigree(this.archive.pedigree(runId));
    this.cache.set(runId, { count: pedigree.size, pedigree });
    if (this.cache.size > CACHED_RUNS) this.cache.delete(this.cache.keys().next().value!);
    return pedigree;
  }

  /** What each ancestor in generation k (below the creature's) contributes to the creature, largest first (then by id), with its score. */
  contributions(c: CreatureRecord, k: number, measure: Measure) {
    const contributions = this.pedigreeOf(c.runId).contributions(c.id, k, measure);
    const fitness = new Map(this.archive.creaturesOf(c.runId, k).map((a) => [a.id, a.fitness]));
    const ancestors = [...contributions.entries()]
      .map(([id, contribution]) => ({ id, contribution, fitness: fitness.get(id) ?? this.archive.getCreature(id)?.fitness ?? null }))
      .sort((a, b) => b.contribution - a.contribution || a.id - b.id);
    return { creature: c.id, runId: c.runId, creatureGeneration: c.generation, generation: k, measure, ancestors };
  }

  /** The pedigree graph around the creature, back `depth` generations. */
  pedigree(c: CreatureRecord, depth: number) {
    return { creature: c.id, runId: c.runId, depth, ...this.pedigreeOf(c.runId).graph(c.id, depth) };
  }

  /** The generation-0 mix of the best creature of every complete generation. */
  convergence(runId: number, measure: Measure) {
    const best = new Map<number, number>();
    for (const s of this.archive.generationStats(runId)) if (s.complete && s.bestCreatureId !== null) best.set(s.generation, s.bestCreatureId);
    return { runId, ...this.pedigreeOf(runId).convergence(best, measure) };
  }

  /** The run's pedigree in the ALife data standard's phylogeny CSV. */
  phylogenyCsv(runId: number): string {
    return alifeCsv(this.archive.pedigree(runId));
  }
}
