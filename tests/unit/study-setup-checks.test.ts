import { readdirSync, readFileSync } from 'node:fs';
import { afterEach, describe, expect, it } from 'vitest';
import { setLanguage } from '../../src/ui/i18n';
import { STUDY_STRINGS } from '../../src/ui/i18n/catalogs/study';
import {
  checkGuardCode, checkParticipantCode, checkPxPerCm, checkStatureCm, checkWeightKg, PARTICIPANT_CODE_MAX, type Checked,
} from '../../src/ui/study/setupChecks';
import { nextLengths, STATURE_RANGE_CM } from '../../src/ui/study/bodyFromMeasures';

const fails = <T>(checked: Checked<T>): string => (checked.ok ? '' : checked.message);

describe('clinician set-up checks', () => {
  afterEach(() => setLanguage('en'));

  it('takes a short pseudonymous code and refuses empty, long or name-like ones with the reason', () => {
    expect(checkParticipantCode('  P-017 ')).toEqual({ ok: true, value: 'P-017' });
    expect(checkParticipantCode('Ü_3.b')).toEqual({ ok: true, value: 'Ü_3.b' });
    expect(fails(checkParticipantCode('   '))).toBe('Enter a participant code.');
    expect(fails(checkParticipantCode('Anna Meier'))).toContain('without spaces');
    expect(fails(checkParticipantCode('x'.repeat(PARTICIPANT_CODE_MAX + 1)))).toContain(`${PARTICIPANT_CODE_MAX} characters`);
    expect(checkParticipantCode('x'.repeat(PARTICIPANT_CODE_MAX)).ok).toBe(true);
  });

  it('asks for a guard code of at least four characters', () => {
    expect(checkGuardCode('abcd').ok).toBe(true);
    expect(fails(checkGuardCode('abc'))).toContain('at least 4');
  });

  it('reads pixels per centimetre with a dot or a comma; empty means not calibrated', () => {
    expect(checkPxPerCm('')).toEqual({ ok: true, value: null });
    expect(checkPxPerCm('37.8')).toEqual({ ok: true, value: 37.8 });
    expect(checkPxPerCm('37,8')).toEqual({ ok: true, value: 37.8 });
    expect(checkPxPerCm('4').ok).toBe(false);
    expect(checkPxPerCm('lots').ok).toBe(false);
  });

  it('reads a height and a weight with a unit range', () => {
    expect(checkStatureCm('168,5', STATURE_RANGE_CM)).toEqual({ ok: true, value: 168.5 });
    expect(fails(checkStatureCm('', STATURE_RANGE_CM))).toContain('from 130 to 210');
    expect(fails(checkWeightKg('12', { min: 25, max: 250 }))).toContain('kilograms');
  });

  it('shares the stature still missing between torso and leg by their lengths', () => {
    const next = nextLengths({ torsoCm: 60, legCm: 80 }, 165, 172, 1);
    expect(next.torsoCm).toBeCloseTo(63, 9);
    expect(next.legCm).toBeCloseTo(84, 9);
    // A centimetre of the lengths gave 1.4 cm of stature: less is asked of them.
    const damped = nextLengths({ torsoCm: 60, legCm: 80 }, 165, 172, 1.4);
    expect(damped.torsoCm + damped.legCm).toBeCloseTo(145, 9);
  });

  it('says the same in German', () => {
    setLanguage('de');
    expect(fails(checkParticipantCode(''))).toBe('Geben Sie einen Teilnehmercode ein.');
    expect(fails(checkPxPerCm('1000'))).toContain('von 5 bis 150');
  });

  it('has every study string in both languages with the same placeholders, and none of the participant view\'s holds a digit', () => {
    expect(Object.keys(STUDY_STRINGS.de).sort()).toEqual(Object.keys(STUDY_STRINGS.en).sort());
    const placeholders = (text: string): string[] => [...text.matchAll(/\{(\w+)\}/g)].map((m) => m[1]).sort();
    for (const [key, text] of Object.entries(STUDY_STRINGS.en)) expect(placeholders(STUDY_STRINGS.de[key]), key).toEqual(placeholders(text));
    // Every key the study mode asks for is in the catalog (a typo would throw on the page).
    const used = readdirSync('src/ui/study').filter((f) => f.endsWith('.ts'))
      .flatMap((f) => [...readFileSync(`src/ui/study/${f}`, 'utf8').matchAll(/'study\.(\w+)'/g)].map((m) => m[1]));
    expect(used.length).toBeGreaterThan(40);
    for (const key of used) expect(STUDY_STRINGS.en, key).toHaveProperty(key);
    const participant = ['wait', 'dialLabel', 'dialThinner', 'dialHeavier', 'dialValueThinner', 'dialValueHeavier', 'dialValueMiddle',
      'confirm', 'answerThinner', 'answerHeavier', 'bodyLeft', 'bodyRight', 'turnLeft', 'turnRight', 'progress', 'breakTitle',
      'breakText', 'continue', 'finishedTitle', 'finishedText', 'leave', 'guardPrompt', 'guardSubmit', 'guardCancel', 'guardWrong',
      'participantRegion'];
    for (const language of ['en', 'de'] as const) {
      for (const key of participant) expect(STUDY_STRINGS[language][key], `${language} ${key}`).toMatch(/^[^\d{}]+$/);
    }
  });
});
