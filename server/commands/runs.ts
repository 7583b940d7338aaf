/** `upright runs`: list the archive's runs. */
import { command, withArchive } from './common.ts';

export default command({
  name: 'runs',
  help: ['list runs'],
  options: {
    db: { type: 'string', value: 'PATH', help: 'the archive (default data/upright.db)' },
    json: { type: 'boolean', help: 'as a JSON array' },
  },
  async run(values) {
    await withArchive(values.db, (archive) => {
      const runs = archive.listRuns();
      if (values.json) {
        process.stdout.write(JSON.stringify(runs.map((r) => ({ id: r.id, status: r.status, preset: r.preset, seed: r.seed, generation: r.generation, createdAt: r.createdAt }))) + '\n');
      } else {
        for (const r of runs) process.stdout.write(`${String(r.id).padStart(4)}  ${r.status.padEnd(9)} ${r.preset.padEnd(12)} seed ${r.seed}  generation ${r.generation}  ${r.createdAt}\n`);
      }
    });
  },
});
