/** Times Rapier's world.step() inside a Simulation, for the benches that compare it with the whole step. */
import type { Simulation } from '../../shared/simulate.ts';

export interface TimedWorld {
  /** The simulation's Rapier world, e.g. to change its integration parameters before stepping. */
  readonly world: { step(): void; integrationParameters: { numSolverIterations: number } };
  /** Milliseconds spent in world.step() so far. */
  ms(): number;
}

export function timeWorldStep(sim: Simulation): TimedWorld {
  // a Rapier creature's physics (shared/simulate.ts's RapierPhysics) holds its world
  const world = (sim as unknown as { physics: { world?: TimedWorld['world'] } }).physics.world;
  if (!world || typeof world.step !== 'function') throw new Error('timeWorldStep: not a Rapier simulation');
  const raw = world.step.bind(world);
  let ms = 0;
  world.step = () => {
    const t = performance.now();
    raw();
    ms += performance.now() - t;
  };
  return { world, ms: () => ms };
}
