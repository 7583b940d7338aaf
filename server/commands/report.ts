/** `upright report`: a run's figures and summary.json, from the archive. */
import { UsageError, command, idArgument, intOption, withArchive } from './common.ts';

export default command({
  name: 'report',
  args: 'RUN_ID',
  help: ['figures (PNG) and summary.json for docs/RESULTS.md, from the archive'],
  options: {
    db: { type: 'string', value: 'PATH', help: 'the archive (default data/upright.db)' },
    out: { type: 'string', value: 'DIR', help: 'where to write them (default docs/figures/run-RUN_ID)' },
    generation: { type: 'string', value: 'K', help: 'the generation whose best creature the contributions are of (default: the last complete)' },
    'no-png': { type: 'boolean', help: 'summary.json and the SVG only, no PNG (no browser needed)' },
  },
  async run(values, positionals) {
    const runId = idArgument(positionals, 'report', 'RUN_ID');
    const generation = values.generation === undefined ? undefined : intOption(values.generation, 'generation', undefined, 0, 100000);
    await withArchive(values.db, async (archive, db) => {
      if (!archive.getRun(runId)) throw new UsageError(`no run ${runId} in ${db}`);
      const { writeReport } = await import('../report.ts');
      const out = values.out ?? `docs/figures/run-${runId}`;
      const s = await writeReport(archive, runId, out, { generation, png: !values['no-png'] });
      process.stdout.write(JSON.stringify({ out, generations: s.generations.length, screening: s.screening, contributors: s.contributionsToFittest.contributors }) + '\n');
    });
  },
});
