import { t } from '../i18n';
/** A panel's elements, found under its own root (a missing one is a broken page, said at once). */
export function part<T extends HTMLElement = HTMLElement>(root: ParentNode, selector: string): T {
  const element = root.querySelector<T>(selector);
  if (!element) throw new Error(`page element ${selector} is missing`);
  return element;
}

/** A new element with its properties and children (a panel builds its DOM with it). */
export function element<K extends keyof HTMLElementTagNameMap>(tag: K, props: Partial<HTMLElementTagNameMap[K]> = {},
  ...children: (Node | string)[]): HTMLElementTagNameMap[K] {
  const node = Object.assign(document.createElement(tag), props);
  node.append(...children);
  return node;
}

/** A new element whose text is the catalog string `key`, rewritten on each switch of language
 * (i18n/staticText.ts applies `data-i18n` over the page). */
export function translated<K extends keyof HTMLElementTagNameMap>(tag: K, key: string,
  props: Partial<HTMLElementTagNameMap[K]> = {}): HTMLElementTagNameMap[K] {
  const node = element(tag, props);
  node.dataset.i18n = key;
  node.textContent = t(key);
  return node;
}

/** Sets `attribute` to the catalog string `key`, kept in the page's language the same way. */
export function translatedAttribute<T extends HTMLElement>(node: T, attribute: string, key: string): T {
  const pairs = (node.dataset.i18nAttr ?? '').split(';').filter((pair) => pair !== '' && !pair.startsWith(`${attribute}:`));
  node.dataset.i18nAttr = [...pairs, `${attribute}:${key}`].join(';');
  node.setAttribute(attribute, t(key));
  return node;
}
