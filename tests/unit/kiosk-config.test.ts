import { describe, expect, it } from 'vitest';
import { KIOSK_STRINGS } from '../../src/ui/i18n/catalogs/kiosk';
import { DEFAULT_KIOSK, KIOSK_VIEWS, checkKioskConfig, kioskInAddress, readKioskFile } from '../../src/ui/kiosk/kioskConfig';

const keys = (reading: ReturnType<typeof readKioskFile>): string[] => reading.problems.map((p) => p.key);

describe('kiosk.json', () => {
  it('no file: kiosk mode off, no problem', () => {
    expect(readKioskFile(null)).toEqual({ config: DEFAULT_KIOSK, problems: [] });
  });

  it('the shipped file reads without a problem and leaves kiosk mode off', async () => {
    const { readFileSync } = await import('node:fs');
    const reading = readKioskFile(readFileSync('public/kiosk.json', 'utf8'));
    expect(reading.problems).toEqual([]);
    expect(reading.config.enabled).toBe(false);
    expect(reading.config.language).toBe('en');
  });

  it('a full file is taken as written', () => {
    const reading = checkKioskConfig({ enabled: true, idleTimeoutS: 60, idlePromptS: 10, language: 'de', views: ['scan', 'edit'],
      protocol: '/protocols/adjustment.json' });
    expect(reading.problems).toEqual([]);
    // Views come in the page's order, whatever the file's.
    expect(reading.config).toEqual({ enabled: true, idleTimeoutS: 60, idlePromptS: 10, language: 'de', views: ['edit', 'scan'],
      protocol: '/protocols/adjustment.json' });
  });

  it('text that is not JSON, or JSON that is no object, turns kiosk mode on with its defaults and says why', () => {
    const broken = readKioskFile('{"enabled": tru');
    expect(broken.config).toEqual({ ...DEFAULT_KIOSK, enabled: true });
    expect(keys(broken)).toEqual(['problem.notJson']);
    expect(String(broken.problems[0].params.reason)).not.toBe('');
    for (const json of [[], 'on', 3, null]) expect(keys(checkKioskConfig(json))).toEqual(['problem.notObject']);
  });

  it('each bad field is named and its default used; the good ones are kept', () => {
    const reading = checkKioskConfig({ enabled: 'yes', idleTimeoutS: 2, idlePromptS: 30, language: 'fr', views: ['edit', 'files'],
      protocol: '../secret.json', idleTimeout: 60 });
    expect(keys(reading).sort()).toEqual(['problem.enabledNotBoolean', 'problem.language', 'problem.protocol', 'problem.seconds',
      'problem.unknownField', 'problem.viewUnknown'].sort());
    expect(reading.config).toEqual({ enabled: true, idleTimeoutS: 120, idlePromptS: 30, language: null, views: ['edit'], protocol: null });
    const seconds = reading.problems.find((p) => p.key === 'problem.seconds')!;
    expect(seconds.params).toMatchObject({ field: 'idleTimeoutS', value: '2', min: 10, max: 3600, fallback: 120 });
    expect(reading.problems.find((p) => p.key === 'problem.unknownField')!.params.field).toBe('idleTimeout');
  });

  it('a missing "enabled", an empty or unknown views list and odd protocol paths', () => {
    expect(keys(checkKioskConfig({}))).toEqual(['problem.enabledMissing']);
    expect(checkKioskConfig({}).config.enabled).toBe(true);
    const empty = checkKioskConfig({ enabled: true, views: [] });
    expect(keys(empty)).toEqual(['problem.viewsNotList']);
    expect(empty.config.views).toEqual(KIOSK_VIEWS);
    expect(checkKioskConfig({ enabled: true, views: ['nothing'] }).config.views).toEqual(KIOSK_VIEWS);
    for (const protocol of ['https://example.org/protocols/a.json', '/protocols/../kiosk.json', '/protocols/a.txt', 7]) {
      expect(keys(checkKioskConfig({ enabled: true, protocol }))).toEqual(['problem.protocol']);
    }
    expect(checkKioskConfig({ enabled: true, protocol: 'protocols/a.json' }).config.protocol).toBe('protocols/a.json');
    expect(checkKioskConfig({ enabled: true, protocol: null }).problems).toEqual([]);
    expect(checkKioskConfig({ enabled: true, idleTimeoutS: Number.NaN }).config.idleTimeoutS).toBe(120);
  });

  it('every problem has its words in English and German, with the same placeholders', () => {
    for (const key of Object.keys(KIOSK_STRINGS.en)) {
      expect(KIOSK_STRINGS.de[key], key).toBeDefined();
      const placeholders = (text: string): string[] => [...text.matchAll(/\{(\w+)\}/g)].map((m) => m[1]).sort();
      expect(placeholders(KIOSK_STRINGS.de[key]), key).toEqual(placeholders(KIOSK_STRINGS.en[key]));
    }
    expect(Object.keys(KIOSK_STRINGS.de).sort()).toEqual(Object.keys(KIOSK_STRINGS.en).sort());
    const all = checkKioskConfig({ enabled: 1, idleTimeoutS: 'x', language: 1, views: 3, protocol: 1, x: 1 });
    for (const p of [...all.problems, ...readKioskFile('x').problems, ...checkKioskConfig([]).problems, ...checkKioskConfig({}).problems,
      ...checkKioskConfig({ enabled: true, views: ['y'] }).problems]) {
      expect(KIOSK_STRINGS.en[p.key], p.key).toBeDefined();
    }
  });

  it('?kiosk in the address turns kiosk mode on, and nothing in it turns it off', () => {
    expect(kioskInAddress('?kiosk')).toBe(true);
    expect(kioskInAddress('?threads=2&kiosk=1')).toBe(true);
    expect(kioskInAddress('?kiosk=0')).toBe(true);
    expect(kioskInAddress('')).toBe(false);
    expect(kioskInAddress('?kiosks')).toBe(false);
  });
});
