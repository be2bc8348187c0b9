/** The page's words: every visible string comes from a catalog per language (one module per
 * area of the page under `catalogs/`, merged here), numbers and units through Intl.NumberFormat.
 * A key missing from a language falls back to English, and a test fails on such gaps. */
import { KIOSK_STRINGS } from './catalogs/kiosk';
import { RESULTS_STRINGS } from './catalogs/results';
import { STUDY_STRINGS } from './catalogs/study';
import { WEIGHT_STRINGS } from './catalogs/weight';
import type { AreaCatalog, Language } from './types';

export { LANGUAGES, type AreaCatalog, type Language } from './types';

const AREAS: Record<string, AreaCatalog> = {
  kiosk: KIOSK_STRINGS,
  results: RESULTS_STRINGS,
  study: STUDY_STRINGS,
  weight: WEIGHT_STRINGS,
};

let current: Language = 'en';
const languageListeners = new Set<(next: Language) => void>();

export function language(): Language {
  return current;
}

export function setLanguage(next: Language): void {
  current = next;
  if (typeof document !== 'undefined') document.documentElement.lang = next;
  for (const listener of languageListeners) listener(next);
}

/** Hears each language change (a panel writes its words again). */
export function onLanguageChange(listener: (next: Language) => void): () => void {
  languageListeners.add(listener);
  return () => languageListeners.delete(listener);
}

/** The string of `key` ("area.name") in the current language, with `{name}` placeholders filled. */
export function t(key: string, params: Record<string, string | number> = {}): string {
  const dot = key.indexOf('.');
  const area = AREAS[key.slice(0, dot)];
  const name = key.slice(dot + 1);
  const text = area?.[current][name] ?? area?.en[name];
  if (text === undefined) throw new Error(`no string ${key} in the catalogs`);
  return text.replace(/\{(\w+)\}/g, (_, p: string) => (p in params ? String(typeof params[p] === 'number' ? formatNumber(params[p] as number) : params[p]) : `{${p}}`));
}

/** A number in the current language's convention (decimal comma in German). */
export function formatNumber(value: number, digits = 1): string {
  return new Intl.NumberFormat(current, { maximumFractionDigits: digits, minimumFractionDigits: 0 }).format(value);
}

/** Every catalog area, for the completeness test. */
export function catalogAreas(): Readonly<Record<string, AreaCatalog>> {
  return AREAS;
}
