/**
 * Links between the pages, relative to the document base so that the app
 * works under a path prefix too. Under /c/… the base is the app root (the
 * server writes a <base> into the viewer page), so the same links work there.
 */
import { archivedCreaturePath } from '../../shared/links.ts';

/** The viewer page of an archived creature, relative to the base: 'c/RUN/ID'. */
export const viewerPath = (runId: number, creatureId: number) => archivedCreaturePath(runId, creatureId).slice(1);

/** The same as an absolute path resolved against the base ('/c/RUN/ID', or '/prefix/c/RUN/ID'), as the dashboard's links carry it. */
export const viewerHref = (runId: number, creatureId: number, baseURI: string = document.baseURI) => new URL(viewerPath(runId, creatureId), baseURI).pathname;

/** The genealogy page of a creature (its own view options: client/genealogy/route.ts). */
export const genealogyHref = (creatureId: number) => `genealogy.html?creature=${creatureId}`;
