/**
 * Browser side of tests/client-parts.test.ts, bundled by esbuild: pieces of
 * the dashboard and genealogy pages, to be fed made-up data in a page with no
 * server (what they draw for a given input, without running an evolution).
 */
import { renderChart } from '../../client/dashboard/chart.ts';
import { renderRunsList } from '../../client/dashboard/runs-list.ts';
import { renderPedigreeGraph } from '../../client/genealogy/pedigree-graph.ts';
import { Tooltip } from '../../client/genealogy/tooltip.ts';

export const parts = { renderChart, renderRunsList, renderPedigreeGraph, Tooltip };
export type Parts = typeof parts;

declare global {
  interface Window {
    parts?: Parts;
  }
}

window.parts = parts;
