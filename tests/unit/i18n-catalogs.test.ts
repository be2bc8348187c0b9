/** The catalogs (src/ui/i18n): every area has the same keys in every language, with the same
 * placeholders, nothing empty, and German that is German; t() fills placeholders and numbers
 * follow the language's convention. */
import { afterEach, describe, expect, it } from 'vitest';
import { checkDensity } from '../../src/ui/stateValidation';
import { readStateHash } from '../../src/ui/urlState';
import { parseStateFile } from '../../src/ui/stateFile';
import { catalogAreas, formatCount, formatFixed, formatNumber, hasString, LANGUAGES, languageFromSearch, onLanguageChange,
  setLanguage, t } from '../../src/ui/i18n';

const placeholders = (text: string): string[] => [...text.matchAll(/\{(\w+)\}/g)].map((m) => m[1]).sort();

afterEach(() => setLanguage('en'));

describe('the catalogs', () => {
  const areas = Object.entries(catalogAreas());

  it('hold the areas of the page, the study and the kiosk', () => {
    expect(areas.map(([name]) => name)).toEqual(expect.arrayContaining(['page', 'body', 'notes', 'scan', 'study', 'kiosk']));
    expect(Object.keys(catalogAreas().page.en).length).toBeGreaterThan(40);
  });

  for (const [area, catalog] of areas) {
    it(`${area}: every key in every language, the same placeholders, no empty string`, () => {
      const english = Object.keys(catalog.en).sort();
      for (const language of LANGUAGES) {
        const keys = Object.keys(catalog[language] ?? {}).sort();
        expect(keys.filter((k) => !english.includes(k)), `${area}.${language}: keys English lacks`).toEqual([]);
        expect(english.filter((k) => !keys.includes(k)), `${area}.${language}: keys missing`).toEqual([]);
        for (const key of english) {
          const text = catalog[language][key];
          expect(text.trim(), `${area}.${key} (${language}) is empty`).not.toBe('');
          expect(placeholders(text), `${area}.${key} (${language}) placeholders`).toEqual(placeholders(catalog.en[key]));
        }
      }
    });

    it(`${area}: the German is not the English copied`, () => {
      const keys = Object.keys(catalog.en);
      const same = keys.filter((key) => catalog.de[key] === catalog.en[key] && /\p{L}{4,}/u.test(catalog.en[key]));
      expect(same.length, `${area}: identical in English and German: ${same.join(', ')}`).toBeLessThanOrEqual(Math.floor(keys.length / 4));
    });
  }
});

describe('t() and the number formats', () => {
  it('fills placeholders, numbers in the language\'s convention', () => {
    expect(t('body.valueCm', { label: 'Waist circumference', value: formatFixed(82, 1) })).toBe('Waist circumference 82.0 centimetres');
    setLanguage('de');
    expect(t('body.valueCm', { label: t('body.measure.waist_circumference'), value: formatFixed(82.35, 1) })).toBe('Taillenumfang 82,4 Zentimeter');
    expect(t('body.massAt', { density: 1010 })).toBe('Masse (bei 1010 kg/m³)');
  });

  it('groups thousands from five digits on, counts always', () => {
    expect(formatNumber(1010, 0)).toBe('1010');
    expect(formatNumber(13348, 0)).toBe('13,348');
    expect(formatCount(1204)).toBe('1,204');
    setLanguage('de');
    expect(formatNumber(13348.25, 2)).toBe('13.348,25');
    expect(formatFixed(0.5, 2)).toBe('0,50');
    expect(formatCount(1204)).toBe('1.204');
  });

  it('throws on a key no catalog holds, and says which', () => {
    expect(hasString('page.title')).toBe(true);
    expect(hasString('page.noSuchKey')).toBe(false);
    expect(() => t('page.noSuchKey')).toThrow(/page\.noSuchKey/);
  });

  it('reads the language from the address and tells listeners of a switch', () => {
    expect(languageFromSearch('?lang=de')).toBe('de');
    expect(languageFromSearch('?x=1&lang=en')).toBe('en');
    expect(languageFromSearch('?lang=fr')).toBeNull();
    expect(languageFromSearch('')).toBeNull();
    const heard: string[] = [];
    const stop = onLanguageChange((next) => heard.push(next));
    setLanguage('de');
    setLanguage('de');
    setLanguage('en');
    stop();
    setLanguage('de');
    expect(heard).toEqual(['de', 'en']);
  });
});

describe('the notices in German', () => {
  it('word the density, the link and the state file in German, with the decimal comma', () => {
    setLanguage('de');
    expect(checkDensity(-5, 1010, t('notes.whatLink')).note)
      .toBe('Der Link: Eine Dichte von -5 kg/m³ liegt außerhalb der 900–1100 kg/m³ menschlicher Körper; es werden 900 kg/m³ verwendet');
    expect(checkDensity(1234.5678, 1010, t('notes.whatStateFile')).note).toMatch(/^Die Zustandsdatei: Eine Dichte von 1234,568 kg\/m³/);
    expect(readStateHash('#sex=female&z=AAA')).toEqual({ kind: 'broken', problem: 'der Körpercode des Links hat 2 Byte, keine ganzen float32-Werte' });
    expect(() => parseStateFile('{')).toThrow('die Datei ist kein JSON');
    setLanguage('en');
    expect(() => parseStateFile('{')).toThrow('the file is not JSON');
  });
});
