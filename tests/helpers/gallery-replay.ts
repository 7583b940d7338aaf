/**
 * Which of a shipped gallery run's featured creatures a test replays. All of
 * them while their replay fits a budget; past it (paper-a in ODE: 105
 * creatures, ≈ 3,500 simulated seconds at 1 ms in ODE, ≈ 30 min on one core)
 * an even spread of the generations' bests — every k-th generation's and the
 * last's — for the smallest k of 1, 2, 5, 10, 20, … that fits. The whole run
 * is replayed by `tests/bench/gallery-replay.ts`.
 */
import type { GalleryCreature, GalleryRun } from '../../shared/gallery.ts';
import { evolutionParamsSchema, type EvolutionParams } from '../../shared/evolution.ts';
import { scheduleFor } from '../../shared/params.ts';
import type { EvaluationResult } from '../../shared/simulate.ts';
import { canonicalize } from './canonical.ts';

/** ODE costs ≈ 2–3× Rapier per physics step (docs/PERFORMANCE.md). */
const ODE_STEP_WEIGHT = 2.5;
/** In Rapier steps: the dearest run replayed whole, paper-a in the authors' world (≈ 0.9 M), with room. */
export const REPLAY_BUDGET = 1_000_000;

export function replayCost(params: EvolutionParams, c: GalleryCreature): number {
  const steps = scheduleFor(params.fitness, c.generation).seconds / params.sim.dt;
  return steps * (params.sim.engine === 'ode' ? ODE_STEP_WEIGHT : 1);
}

/** The stored result's parts a replay must give again, bit for bit (-0, NaN and the last ulp count). */
const resultBits = (x: Pick<EvaluationResult, 'fitness' | 'area' | 'damage' | 'steps' | 'gait'> & { flags: readonly string[] }) =>
  JSON.stringify(canonicalize({ fitness: x.fitness, area: x.area, damage: x.damage, steps: x.steps, gait: x.gait, flags: x.flags }));

export function replaysExactly(c: GalleryCreature, r: EvaluationResult): boolean {
  return resultBits(c) === resultBits(r);
}

const sum = (xs: number[]) => xs.reduce((a, b) => a + b, 0);

export function featuredToReplay(run: GalleryRun, budget = REPLAY_BUDGET): { creatures: GalleryCreature[]; every: number | null } {
  const params = evolutionParamsSchema.parse(run.params);
  const cost = (cs: GalleryCreature[]) => sum(cs.map((c) => replayCost(params, c)));
  const featured = run.creatures.filter((c) => c.featured !== null);
  if (cost(featured) <= budget) return { creatures: featured, every: null };
  const bests = featured.filter((c) => c.featured!.startsWith('best of generation'));
  const last = Math.max(...bests.map((c) => c.generation));
  for (let k = 1; ; ) {
    const pick = bests.filter((c) => c.generation % k === 0 || c.generation === last);
    if (cost(pick) <= budget || pick.length <= 2) return { creatures: pick, every: k };
    k = nextStride(k);
  }
}

/** 1, 2, 5, 10, 20, 50, 100, … */
function nextStride(k: number): number {
  const mag = 10 ** Math.floor(Math.log10(k));
  const lead = k / mag;
  return lead === 1 ? 2 * mag : lead === 2 ? 5 * mag : 10 * mag;
}
