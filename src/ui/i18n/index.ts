/** The page's words: every visible string comes from a catalog per language (one module per
 * area of the page under `catalogs/`, merged here), numbers and units through Intl.NumberFormat.
 * A key missing from a language falls back to English, and a test fails on such gaps. */
import { BODY_STRINGS } from './catalogs/body';
import { KIOSK_STRINGS } from './catalogs/kiosk';
import { NOTES_STRINGS } from './catalogs/notes';
import { PAGE_STRINGS } from './catalogs/page';
import { RESULTS_STRINGS } from './catalogs/results';
import { SCAN_STRINGS } from './catalogs/scan';
import { STUDY_STRINGS } from './catalogs/study';
import { WEIGHT_STRINGS } from './catalogs/weight';
import { LANGUAGES, type AreaCatalog, type Language } from './types';

export { LANGUAGES, type AreaCatalog, type Language } from './types';

const AREAS: Record<string, AreaCatalog> = {
  page: PAGE_STRINGS, body: BODY_STRINGS, notes: NOTES_STRINGS, scan: SCAN_STRINGS,
  kiosk: KIOSK_STRINGS, results: RESULTS_STRINGS, study: STUDY_STRINGS, weight: WEIGHT_STRINGS,
};

let current: Language = 'en';
const listeners = new Set<(next: Language) => void>();

export function language(): Language {
  return current;
}

/** Switches the page's language: `<html lang>` follows, and every listener re-renders its words. */
export function setLanguage(next: Language): void {
  const changed = next !== current;
  current = next;
  if (typeof document !== 'undefined') document.documentElement.lang = next;
  if (changed) for (const listener of listeners) listener(next);
}

/** Calls `listener` after each switch of language; returns the call that removes it. */
export function onLanguageChange(listener: (next: Language) => void): () => void {
  listeners.add(listener);
  return () => listeners.delete(listener);
}

/** The language a page address asks for (`?lang=de`), or null when it names none we have. */
export function languageFromSearch(search: string): Language | null {
  const asked = new URLSearchParams(search).get('lang');
  return LANGUAGES.find((l) => l === asked) ?? null;
}

function lookup(key: string): string | undefined {
  const dot = key.indexOf('.');
  const area = AREAS[key.slice(0, dot)];
  const name = key.slice(dot + 1);
  return area?.[current][name] ?? area?.en[name];
}

/** Whether the catalogs hold `key` (for names that come from the bundle, such as measurements). */
export function hasString(key: string): boolean {
  return lookup(key) !== undefined;
}

/** The string of `key` ("area.name") in the current language, with `{name}` placeholders filled
 * (a number parameter is written with formatNumber; pass a string for another precision). */
export function t(key: string, params: Record<string, string | number> = {}): string {
  const text = lookup(key);
  if (text === undefined) throw new Error(`no string ${key} in the catalogs`);
  return text.replace(/\{(\w+)\}/g, (_, p: string) => (p in params ? String(typeof params[p] === 'number' ? formatNumber(params[p] as number) : params[p]) : `{${p}}`));
}

/** A number in the current language's convention (decimal comma in German), at most `digits`
 * decimals; thousands are grouped from five digits on (1010 kg/m³, 13,348 vertices). */
export function formatNumber(value: number, digits = 1): string {
  return new Intl.NumberFormat(current, { maximumFractionDigits: digits, minimumFractionDigits: 0, useGrouping: grouped(value) }).format(value);
}

/** Grouping from five integer digits on, the rule of both languages' style guides (DIN 5008). */
const grouped = (value: number): boolean => Math.abs(value) >= 10_000;

/** A number with exactly `digits` decimals (readouts, slider values): 82.0 cm stays 82.0 cm. */
export function formatFixed(value: number, digits: number): string {
  return new Intl.NumberFormat(current, { maximumFractionDigits: digits, minimumFractionDigits: digits, useGrouping: grouped(value) }).format(value);
}

/** A count, thousands always grouped (1,204 vertices; 1.204 Punkte). */
export function formatCount(value: number): string {
  return new Intl.NumberFormat(current, { maximumFractionDigits: 0 }).format(value);
}

/** Every catalog area, for the completeness test. */
export function catalogAreas(): Readonly<Record<string, AreaCatalog>> {
  return AREAS;
}
