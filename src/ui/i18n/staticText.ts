/** The page's own markup in the current language: an element with `data-i18n="area.key"` gets
 * that string as its text, `data-i18n-attr="aria-label:area.key;title:area.key2"` sets the
 * attributes, and `data-i18n-value` fills a `{value}` placeholder with a number in the
 * language's convention. Applied at start and after every switch of language. */
import { formatNumber, t } from './index';

export function applyStaticText(root: ParentNode = document): void {
  root.querySelectorAll<HTMLElement>('[data-i18n]').forEach((element) => {
    const text = t(element.dataset.i18n ?? '', params(element));
    if (element.textContent !== text) element.textContent = text;
  });
  root.querySelectorAll<HTMLElement>('[data-i18n-attr]').forEach((element) => {
    for (const pair of (element.dataset.i18nAttr ?? '').split(';')) {
      const colon = pair.indexOf(':');
      if (colon > 0) element.setAttribute(pair.slice(0, colon).trim(), t(pair.slice(colon + 1).trim(), params(element)));
    }
  });
}

const params = (element: HTMLElement): Record<string, string> => staticTextParams(element.dataset.i18nValue);

/** The placeholders of a `data-i18n-value` (a number, written in the language's convention). */
export function staticTextParams(value: string | undefined): Record<string, string> {
  return value === undefined ? {} : { value: formatNumber(Number(value), 3) };
}
