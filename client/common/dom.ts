/** Looking up the page's parts: every page marks them with data-testid, for its code and its tests alike. */

/** The element marked data-testid="testId" under root; a page without it is a bug, so it throws saying which. */
export function byTestId<T extends Element = HTMLElement>(testId: string, root: ParentNode = document): T {
  const el = root.querySelector<T & Element>(`[data-testid="${testId}"]`);
  if (!el) throw new Error(`the page has no [data-testid="${testId}"]`);
  return el;
}
