/** The top bar's language switch (English / Deutsch). The choice lives in the page's address
 * (`?lang=de`), never in storage, so a shared link or a kiosk's start page sets it and a reload
 * keeps it; the body state in the hash is left as it is. */
import { LANGUAGES, language, languageFromSearch, onLanguageChange, setLanguage, type Language } from '../i18n';
import { applyStaticText } from '../i18n/staticText';
import { part } from './dom';

/** Sets the language the address asks for and writes the page's own markup in it; call before
 * the panels are mounted, so that they build their words in that language. */
export function startLanguage(): void {
  setLanguage(languageFromSearch(location.search) ?? 'en');
  applyStaticText(document);
  onLanguageChange(() => applyStaticText(document));
}

export function mountLanguageSwitch(root: HTMLElement): void {
  const select = part<HTMLSelectElement>(root, '#language');
  select.value = language();
  select.addEventListener('change', () => {
    const next = LANGUAGES.find((l) => l === select.value);
    if (!next) return;
    history.replaceState(history.state, '', addressWith(next));
    setLanguage(next);
  });
  onLanguageChange((next) => {
    select.value = next;
  });
}

/** The page's address with `lang` set (English, the default, is left out of it). */
function addressWith(next: Language): string {
  const url = new URL(location.href);
  if (next === 'en') url.searchParams.delete('lang');
  else url.searchParams.set('lang', next);
  return `${url.pathname}${url.search}${url.hash}`;
}
