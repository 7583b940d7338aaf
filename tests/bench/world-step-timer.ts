/** Times Rapier's world.step() inside a Simulation, for the benches that compare it with the whole step. */
import type { Simulation } from '../../shared/simulate.ts';

export interface TimedWorld {
  /** The simulation's Rapier world, e.g. to change its integration parameters before stepping. */
  readonly world: { step(): void; integrationParameters: { numSolverIterations: number } };
  /** Milliseconds spent in world.step() so far. */
  ms(): number;
}

export function timeWorldStep(sim: Simulation): TimedWorld {
  const world = (sim as unknown as { world: TimedWorld['world'] }).world;
  const raw = world.step.bind(world);
  let ms = 0;
  world.step = () => {
    const t = performance.now();
    raw();
    ms += performance.now() - t;
  };
  return { world, ms: () => ms };
}
