/** The results' strings: German has every English key, with the same placeholders, so no
 * number or name goes missing from a sentence in either language. */
import { describe, expect, it } from 'vitest';
import { RESULTS_STRINGS } from '../../src/ui/i18n/catalogs/results';
import { catalogAreas, setLanguage, t } from '../../src/ui/i18n';

const placeholders = (text: string): string[] => [...text.matchAll(/\{(\w+)\}/g)].map((m) => m[1]).sort();

describe('results catalog', () => {
  it('has the same keys and placeholders in English and German', () => {
    expect(Object.keys(RESULTS_STRINGS.de).sort()).toEqual(Object.keys(RESULTS_STRINGS.en).sort());
    for (const [key, text] of Object.entries(RESULTS_STRINGS.en)) {
      expect(placeholders(RESULTS_STRINGS.de[key]), key).toEqual(placeholders(text));
      expect(RESULTS_STRINGS.de[key].trim().length, key).toBeGreaterThan(0);
    }
  });

  it('is registered, and German numbers take the decimal comma', () => {
    expect(catalogAreas().results).toBe(RESULTS_STRINGS);
    setLanguage('de');
    try {
      expect(t('results.calibration.result', { pxPerCm: 40.7 })).toBe('Ergebnis: 40,7 CSS-px pro cm');
    } finally {
      setLanguage('en');
    }
  });
});
