/** `upright gallery`: write a gallery file from archived runs, or import one into an archive. */
import { existsSync, mkdirSync, renameSync, writeFileSync } from 'node:fs';
import { dirname, relative, resolve } from 'node:path';
import type { GalleryRun } from '../../shared/gallery.ts';
import { UsageError, command, intOption, withArchive } from './common.ts';

export default command({
  name: 'gallery',
  help: [
    'write a gallery file (default public/gallery.json.gz; gzip when FILE ends in .gz): per run its',
    'parameters, statistics, the best creature of each generation and',
    'the K (default 5) best distinct scores of the last, with all',
    'their ancestors; --keep: the runs of that gallery file first, as they are',
    '(a --from run that is a kept one, bred on since, takes its place)',
  ],
  formHelp: ["add a gallery file's runs to an archive now"],
  options: {
    from: { type: 'string', multiple: true, value: 'DB:RUN[:TITLE]', required: true, help: 'a run of an archive, and its title in the gallery' },
    description: { type: 'string', multiple: true, value: 'TEXT', help: 'the description of each --from run, in the same order' },
    top: { type: 'string', value: 'K', help: 'the best distinct scores of the last generation to feature (default 5)' },
    keep: { type: 'string', value: 'FILE', help: 'a gallery file whose runs come first, unchanged' },
    lead: { type: 'boolean', help: "with --keep: the --from runs come first instead (the dashboard opens on the gallery's first run)" },
    out: { type: 'string', value: 'FILE', help: 'the file to write (default public/gallery.json.gz)' },
    import: { type: 'string', value: 'FILE', required: true, form: 1, help: "add this gallery file's runs to the archive --db" },
    db: { type: 'string', value: 'PATH', form: 1, help: 'the archive to import into (default data/upright.db)' },
  },
  async run(values, positionals) {
    if (positionals.length) throw new UsageError(`gallery takes no positional arguments (got "${positionals[0]}"): name runs with --from DB:RUN`);
    const { DEFAULT_GALLERY, buildGalleryRun, encodeGalleryFile, galleryOf, importGalleryFile, readGallery } = await import('../gallery.ts');
    const { GalleryError } = await import('../../shared/gallery.ts');
    const toUsage = (e: unknown) => (e instanceof GalleryError ? new UsageError(e.message) : e);

    if (values.import !== undefined) {
      if (values.from || values.description || values.top !== undefined || values.out !== undefined || values.keep !== undefined || values.lead) {
        throw new UsageError('--import adds a gallery file to the archive --db: it takes no --from, --description, --top, --keep, --lead or --out');
      }
      if (!existsSync(values.import)) throw new UsageError(`no gallery file at ${values.import}`);
      const file = values.import;
      await withArchive(values.db, (archive, db) => {
        try {
          const r = importGalleryFile(archive, file);
          process.stdout.write(JSON.stringify({ db, runs: r.runs, titles: r.gallery.runs.map((x) => x.title) }) + '\n');
        } catch (e) {
          throw toUsage(e);
        }
      });
      return;
    }

    if (values.db !== undefined) throw new UsageError('--db is for --import; name the runs of a gallery with --from DB:RUN');
    const specs = (values.from ?? []).map(parseFromSpec);
    if (specs.length === 0) throw new UsageError('gallery needs at least one --from DB:RUN[:TITLE] (or --import FILE)');
    const descriptions = values.description ?? [];
    if (descriptions.length > 0 && descriptions.length !== specs.length) {
      throw new UsageError(`--description is given ${descriptions.length} times for ${specs.length} --from: give one per run, in the same order, or none`);
    }
    const seen = new Set<string>();
    for (const s of specs) {
      const key = `${resolve(s.db)}:${s.runId}`;
      if (seen.has(key)) throw new UsageError(`--from ${s.db}:${s.runId} is given twice`);
      seen.add(key);
      if (!existsSync(s.db)) throw new UsageError(`--from ${s.db}:${s.runId}: no archive at ${s.db}`);
    }
    const top = intOption(values.top, 'top', 5, 0, 1000);
    const out = values.out ?? DEFAULT_GALLERY;
    if (values.lead && values.keep === undefined) throw new UsageError('--lead puts the --from runs before those of --keep FILE: give --keep');
    let kept: GalleryRun[] = [];
    if (values.keep !== undefined) {
      if (!existsSync(values.keep)) throw new UsageError(`--keep ${values.keep}: no gallery file there`);
      try {
        kept = readGallery(values.keep).gallery.runs;
      } catch (e) {
        throw e instanceof GalleryError ? new UsageError(`--keep ${values.keep}: ${e.message}`) : e;
      }
    }

    const runs: { run: GalleryRun; db: string; last: number }[] = [];
    for (const [i, s] of specs.entries()) {
      await withArchive(s.db, (archive) => {
        try {
          const run = archive.getRun(s.runId);
          if (!run) throw new UsageError(`--from ${s.db}:${s.runId}: no run ${s.runId} in ${s.db}`);
          const g = buildGalleryRun(archive, { runId: s.runId, title: s.title, description: descriptions[i] }, { top });
          const last = g.generations.at(-1)!.generation;
          if (run.status !== 'finished') {
            process.stderr.write(`upright: run ${s.runId} of ${s.db} is ${run.status}: the gallery holds its complete generations 0–${last}\n`);
          }
          runs.push({ run: g, db: s.db, last });
        } catch (e) {
          throw e instanceof GalleryError ? new UsageError(`--from ${s.db}:${s.runId}: ${e.message}`) : e;
        }
      });
    }
    // A kept run that a --from run is (bred on since, or rebuilt) gives way to it: in its place, or to the front with --lead.
    const replaced: string[] = [];
    const added: GalleryRun[] = [];
    for (const { run } of runs) {
      const k = kept.findIndex((x) => sameRun(x, run));
      if (k < 0) {
        added.push(run);
        continue;
      }
      replaced.push(kept[k].title);
      process.stderr.write(`upright: "${run.title}" is the kept run "${kept[k].title}" (generations 0–${kept[k].generations.at(-1)!.generation} there): it takes its place\n`);
      if (values.lead) {
        kept.splice(k, 1);
        added.push(run);
      } else kept[k] = run;
    }
    let gallery;
    try {
      gallery = galleryOf(values.lead ? [...added, ...kept] : [...kept, ...added]);
    } catch (e) {
      throw toUsage(e);
    }
    const text = JSON.stringify(gallery) + '\n';
    mkdirSync(dirname(resolve(out)), { recursive: true });
    // a whole file or the old one: the server may read it at any moment
    const tmp = `${out}.${process.pid}.tmp`;
    const bytes = encodeGalleryFile(out, text);
    writeFileSync(tmp, bytes);
    renameSync(tmp, out);
    const summary = {
      out: relative(process.cwd(), resolve(out)) || out,
      bytes: bytes.length,
      jsonBytes: Buffer.byteLength(text),
      creatures: gallery.runs.reduce((n, r) => n + r.creatures.length, 0),
      kept: kept.filter((r) => !runs.some((x) => x.run === r)).map((r) => r.title),
      replaced,
      runs: runs.map(({ run, db, last }) => ({
        title: run.title,
        from: `${db}:${run.source.runId}`,
        generations: `0–${last}`,
        creatures: run.creatures.length,
        featured: run.creatures.filter((c) => c.featured !== null).length,
        of: run.source.creatures,
      })),
    };
    process.stdout.write(JSON.stringify(summary) + '\n');

  },
});

/** The same run: its creation time, preset, seed and parameters but the generation count (which breeding on raises). */
function sameRun(a: GalleryRun, b: GalleryRun): boolean {
  const bred = (r: GalleryRun) => JSON.stringify({ ...r.params, generations: 0 });
  return a.source.createdAt === b.source.createdAt && a.preset === b.preset && a.seed === b.seed && bred(a) === bred(b);
}

/** `--from DB:RUN[:TITLE]`: the archive path runs up to the first `:RUN` (digits) that ends the spec or precedes the title. */
function parseFromSpec(spec: string): { db: string; runId: number; title?: string } {
  const m = /^(.+?):(\d{1,15})(?::(.*))?$/s.exec(spec);
  if (!m) throw new UsageError(`--from must be DB:RUN or DB:RUN:TITLE (e.g. data/paper-b.db:1:Paper B), got "${spec}"`);
  const runId = Number(m[2]);
  if (runId < 1) throw new UsageError(`--from ${spec}: the run id must be a positive integer`);
  const title = m[3]?.trim();
  if (m[3] !== undefined && !title) throw new UsageError(`--from ${spec}: the title after the run id is empty`);
  return { db: m[1], runId, ...(title ? { title } : {}) };
}

