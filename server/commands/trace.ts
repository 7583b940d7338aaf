/** `upright trace`: an archived creature simulated again, its gait over time. */
import { applySettings, evaluationParamsFor } from '../../shared/evolution.ts';
import { loadNodeEngineFor } from '../node-engine.ts';
import { UsageError, command, idArgument, parametersOption, withArchive } from './common.ts';

export default command({
  name: 'trace',
  args: 'CREATURE_ID',
  help: [
    "simulate an archived creature again and print its gait class, its head's",
    'path and height against the threshold, its highest box and the boxes',
    'on the ground every SECONDS (default every step, 10 ms at most)',
    "(--set sim.dt=0.001: the same creature under its run's parameters so changed, a what-if; the archive is not touched)",
  ],
  options: {
    db: { type: 'string', value: 'PATH', help: 'the archive (default data/upright.db)' },
    every: { type: 'string', value: 'SECONDS', help: 'the sampling interval, in (0, 600]' },
    json: { type: 'boolean', help: 'every sample as JSON' },
    set: { type: 'string', multiple: true, value: 'PATH=VALUE', help: 'replay with a sim.* or fitness.* parameter changed (docs/parameters.md)' },
  },
  async run(values, positionals) {
    const id = idArgument(positionals, 'trace', 'CREATURE_ID');
    const every = values.every === undefined ? undefined : Number(values.every); // default: every step, 10 ms at most
    if (every !== undefined && (!Number.isFinite(every) || every <= 0 || every > 600)) throw new UsageError(`--every must be a number of seconds in (0, 600], got "${values.every}"`);
    await withArchive(values.db, async (archive, db) => {
      const c = archive.getCreature(id);
      if (!c) throw new UsageError(`no creature ${id} in ${db}`);
      const settings = values.set ?? [];
      for (const s of settings) {
        if (!/^(sim|fitness)\./.test(s)) throw new UsageError(`--set ${s}: only sim.* and fitness.* parameters change how a creature is simulated and scored`);
      }
      const runParams = archive.getRun(c.runId)!.params;
      const params = evaluationParamsFor(settings.length ? parametersOption(() => applySettings(runParams, settings)) : runParams, c.generation);
      const { traceCreature, formatTrace } = await import('../trace.ts');
      const trace = traceCreature(await loadNodeEngineFor(params.sim), c.genome, params, every);
      // a what-if is not a replay: its score is expected to differ from the archive's
      const replayed = settings.length
        ? `with ${settings.join(', ')} it scores ${trace.result.fitness} (a what-if: not the archived score)`
        : trace.result.fitness === c.fitness
          ? 'replays its archived score exactly'
          : `MISMATCH: archived ${c.fitness}, replayed ${trace.result.fitness}`;
      if (values.json) {
        process.stdout.write(JSON.stringify({ id, runId: c.runId, generation: c.generation, fitness: c.fitness, replayed: trace.result.fitness, ...(settings.length ? { settings } : {}), z0: trace.z0, sampleSteps: trace.sampleSteps, sampleSeconds: trace.sampleSeconds, summary: trace.summary, samples: trace.samples }) + '\n');
      } else {
        // flags and notes say why a score is 0 or cut short (a blow-up, a fall that ends the evaluation)
        const why = [...trace.result.flags.map((f) => `flagged: ${f}`), ...trace.result.notes.map((n) => `note: ${n}`)].map((l) => `${l}\n`).join('');
        process.stdout.write(`creature ${id} (run ${c.runId}, generation ${c.generation}): fitness ${c.fitness}; ${replayed}\n${why}${formatTrace(trace)}\n`);
      }
      if (!settings.length && trace.result.fitness !== c.fitness) process.exitCode = 1;
    });
  },
});
