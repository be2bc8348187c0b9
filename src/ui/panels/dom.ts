/** A panel's elements, found under its own root (a missing one is a broken page, said at once). */
export function part<T extends HTMLElement = HTMLElement>(root: ParentNode, selector: string): T {
  const element = root.querySelector<T>(selector);
  if (!element) throw new Error(`page element ${selector} is missing`);
  return element;
}
