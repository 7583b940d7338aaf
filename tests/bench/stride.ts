/**
 * How every generation's best creature of one run leaves the ground and comes
 * back to it: for each flight (a run of scored steps with nothing on the
 * ground), the ground set of the step before it (the take-off) and after it
 * (the landing), and whether the foot alone at that moment is the front one.
 * The front foot is the start-foot whose centre lies further along the
 * head's net horizontal travel over the scored steps (decided before looking
 * at any creature: the paper's galloper [a] is "front foot jumps, back foot
 * takes the landing"). Replays each creature and checks its archived score.
 *
 *   node --import tsx tests/bench/stride.ts --db data/authors-b-c19.db --run 1 [--json]
 */
import { GaitAccumulator } from '../../shared/gait.ts';
import { STATE_STRIDE } from '../../shared/kernel.ts';
import { Simulation } from '../../shared/simulate.ts';
import { openRunBests } from './run-bests.ts';

interface Event { ground: number[]; front: number }

const { archive, engine, bests, json } = await openRunBests();
const rows = [];
for (const { creature: c, params } of bests) {
  const sim = new Simulation(engine, c.genome, params);
  try {
    const gait = GaitAccumulator.for(sim);
    const h = sim.headIndex * STATE_STRIDE;
    let feet: readonly [number, number] = [-1, -1];
    let start: [number, number] | null = null;
    let end: [number, number] = [0, 0];
    // per scored step: its ground set and the two feet's horizontal centres
    const steps: { ground: number[]; a: [number, number]; b: [number, number] }[] = [];
    do {
      const g = gait.observe(sim);
      if (!g) continue;
      const s = sim.state;
      feet = sim.startFeet;
      if (!start) start = [s[h], s[h + 2]];
      end = [s[h], s[h + 2]];
      if (feet[0] < 0) continue;
      const at = (i: number): [number, number] => [s[i * STATE_STRIDE], s[i * STATE_STRIDE + 2]];
      steps.push({ ground: [...g.ground].sort((x, y) => x - y), a: at(feet[0]), b: at(feet[1]) });
    } while (sim.step());
    const exact = sim.result().fitness === c.fitness;
    const dx = end[0] - (start?.[0] ?? 0), dz = end[1] - (start?.[1] ?? 0);
    const n = Math.hypot(dx, dz) || 1;
    const along = (p: [number, number]) => (p[0] * dx + p[1] * dz) / n;
    const frontAt = (i: number) => (along(steps[i].a) >= along(steps[i].b) ? feet[0] : feet[1]);
    const takeoffs: Event[] = [], landings: Event[] = [];
    for (let i = 1; i < steps.length; i++) {
      const was = steps[i - 1].ground.length === 0, is = steps[i].ground.length === 0;
      if (is && !was) takeoffs.push({ ground: steps[i - 1].ground, front: frontAt(i - 1) });
      if (was && !is) landings.push({ ground: steps[i].ground, front: frontAt(i) });
    }
    // of the events on one start-foot alone, how many were on the front one
    const tally = (events: Event[]) => {
      const bySet: Record<string, number> = {};
      let single = 0, front = 0;
      for (const e of events) {
        const k = e.ground.join('+');
        bySet[k] = (bySet[k] ?? 0) + 1;
        if (e.ground.length === 1 && feet.includes(e.ground[0])) {
          single++;
          if (e.ground[0] === e.front) front++;
        }
      }
      return { count: events.length, bySet, onOneFoot: single, onFrontFoot: front };
    };
    rows.push({ generation: c.generation, id: c.id, fitness: c.fitness, exact, feet, takeoffs: tally(takeoffs), landings: tally(landings) });
  } finally {
    sim.dispose();
  }
}
if (json) console.log(JSON.stringify(rows));
else {
  const sets = (t: { bySet: Record<string, number> }) =>
    Object.entries(t.bySet).sort((x, y) => y[1] - x[1]).map(([k, v]) => `${k} ${v}`).join(', ') || '-';
  const share = (t: { onOneFoot: number; onFrontFoot: number }) =>
    t.onOneFoot ? `${Math.round((100 * t.onFrontFoot) / t.onOneFoot)}% on the front foot` : '-';
  for (const r of rows) {
    console.log(
      `gen ${String(r.generation).padStart(3)}  #${r.id}  f ${r.fitness.toFixed(2).padStart(8)}  feet ${r.feet[0]}+${r.feet[1]}  ` +
        `${r.takeoffs.count} flights; take-off from ${sets(r.takeoffs)} (${share(r.takeoffs)}); landing on ${sets(r.landings)} (${share(r.landings)})` +
        (r.exact ? '' : '  (replay differs!)'),
    );
  }
}
archive.close();
