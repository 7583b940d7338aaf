/**
 * The table of viewer links in docs/RESULTS.md ("The gallery"): where each
 * shipped run and its best creature are on a first start, when the server
 * imports public/gallery.json.gz into an empty archive. The ids are the
 * import's own (it renumbers creatures), so the table is written from a real
 * import, by tests/gallery-links.test.ts (through param-docs.ts' withGenerated), and checked there.
 */
import type { Archive } from './archive.ts';
import type { Gallery } from '../shared/gallery.ts';

export const LINKS_START = '<!-- generated from public/gallery.json.gz (tests/gallery-links.test.ts): rebuild it, do not edit this -->';
export const LINKS_END = '<!-- end of gallery links -->';

/** The rows, one per run of `gallery`, imported into `archive` as `runIds` (importGallery's answer, in the file's order). */
export function galleryLinksMarkdown(archive: Archive, gallery: Gallery, runIds: readonly number[], origin = 'http://127.0.0.1:3000'): string {
  const lines = ['| run (in the dashboard\'s order) | its best creature, last generation | viewer | genealogy |', '|---|---|---|---|'];
  gallery.runs.forEach((g, k) => {
    const runId = runIds[k];
    const last = archive.generationStats(runId).filter((s) => s.bestCreatureId !== null).at(-1);
    if (!last) throw new Error(`gallery run "${g.title}" has no best creature`);
    const c = archive.getCreature(last.bestCreatureId!)!;
    const title = g.title.replace(/\|/g, '\\|');
    lines.push(
      `| ${title} (run ${runId}) | #${c.id}, generation ${c.generation}, ${c.fitness.toFixed(2)} | [/c/${runId}/${c.id}](${origin}/c/${runId}/${c.id}) | [ancestry](${origin}/genealogy.html?creature=${c.id}) |`,
    );
  });
  return lines.join('\n');
}
