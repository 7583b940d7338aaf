/**
 * docs/RESULTS.md's table of viewer links is what a first start gives: the
 * shipped gallery imported into an empty archive puts each run and its best
 * creature at the ids the table names.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { Archive } from '../server/archive.ts';
import { importGalleryOnFirstStart, readGallery } from '../server/gallery.ts';
import { LINKS_END, LINKS_START, galleryLinksMarkdown } from '../server/gallery-docs.ts';
import { withGenerated } from '../server/param-docs.ts';

const root = new URL('../', import.meta.url);

describe("docs/RESULTS.md's viewer links", () => {
  it('name the runs and creatures a first start imports the shipped gallery as', () => {
    const archive = Archive.open(':memory:');
    try {
      const file = new URL('public/gallery.json.gz', root).pathname;
      const first = importGalleryOnFirstStart(archive, file);
      expect(first.action, first.message).toBe('imported');
      const { gallery } = readGallery(file);
      const body = galleryLinksMarkdown(archive, gallery, first.runs);
      // the lead run opens the dashboard; its row comes first
      expect(body.split('\n')[2]).toContain(gallery.runs[0].title);
      const url = new URL('docs/RESULTS.md', root);
      const doc = readFileSync(url, 'utf8');
      expect(doc).toContain(LINKS_START);
      expect(doc).toContain(LINKS_END);
      const want = withGenerated(doc, body, LINKS_START, LINKS_END);
      // UPDATE_DOCS=1 rewrites the table instead of comparing it
      if (process.env.UPDATE_DOCS) writeFileSync(url, want);
      else expect(doc, 'docs/RESULTS.md\'s gallery links are stale: UPDATE_DOCS=1 npx vitest run tests/gallery-links.test.ts').toBe(want);
    } finally {
      archive.close();
    }
  }, 60_000);
});
