/** `upright export`: a run's creatures as JSON lines, or its ALife phylogeny CSV. */
import { alifeCsv } from '../../shared/genealogy.ts';
import { UsageError, command, idArgument, withArchive } from './common.ts';

export default command({
  name: 'export',
  args: 'RUN_ID',
  help: ['one JSON line per creature, or the ALife phylogeny CSV'],
  options: {
    db: { type: 'string', value: 'PATH', help: 'the archive (default data/upright.db)' },
    format: { type: 'string', value: 'jsonl|alife', help: 'JSON lines (default), or the ALife data standard phylogeny CSV' },
    positions: { type: 'boolean', help: 'without ids, parents by (generation, index): two runs of one seed export the same lines' },
  },
  async run(values, positionals) {
    const runId = idArgument(positionals, 'export', 'RUN_ID');
    const format = values.format ?? 'jsonl';
    if (format !== 'jsonl' && format !== 'alife') throw new UsageError('--format must be jsonl or alife');
    await withArchive(values.db, (archive, db) => {
      if (!archive.getRun(runId)) throw new UsageError(`no run ${runId} in ${db}`);
      if (format === 'alife') {
        if (values.positions) throw new UsageError('--positions applies to --format jsonl only (the phylogeny CSV is made of ids)');
        // the ALife data standard's phylogeny CSV: id, ancestor_list, origin_time (+ fitness, operator)
        process.stdout.write(alifeCsv(archive.pedigree(runId)));
        return;
      }
      // Ids follow the order creatures finished in, which varies from run to run; a creature's place,
      // (generation, index), does not: parentsAt gives the parents by place, and --positions leaves the
      // ids out altogether, so that two runs of the same seed and parameters export the same text.
      const PLACE = 2 ** 21; // above any index (populations are at most 100,000)
      const at = new Map<number, number>(); // id → generation · PLACE + index, for the parents that follow
      const place = (id: number | null) => {
        const p = id === null ? undefined : at.get(id);
        return p === undefined ? null : [Math.floor(p / PLACE), p % PLACE];
      };
      for (const c of archive.iterateCreatures(runId)) {
        at.set(c.id, c.generation * PLACE + c.index);
        const line = {
          ...(values.positions ? {} : { id: c.id }),
          generation: c.generation,
          index: c.index,
          genome: c.genome,
          fitness: c.fitness,
          area: c.area,
          damage: c.damage,
          flags: c.flags,
          gait: c.gait,
          ...(values.positions ? {} : { parents: [c.parentA, c.parentB] }),
          parentsAt: [place(c.parentA), place(c.parentB)],
          operator: c.operator,
          elite: c.elite,
        };
        process.stdout.write(JSON.stringify(line) + '\n');
      }
    });
  },
});
