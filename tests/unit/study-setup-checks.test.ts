import { afterEach, describe, expect, it } from 'vitest';
import { setLanguage } from '../../src/ui/i18n';
import { STUDY_STRINGS } from '../../src/ui/i18n/catalogs/study';
import { checkGuardCode, checkParticipantCode, checkPxPerCm, PARTICIPANT_CODE_MAX } from '../../src/ui/study/setupChecks';

const fails = (checked: { ok: boolean }): string => (checked.ok ? '' : (checked as { message: string }).message);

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
    expect(checkPxPerCm('9').ok).toBe(false);
    expect(checkPxPerCm('lots').ok).toBe(false);
  });

  it('says the same in German', () => {
    setLanguage('de');
    expect(fails(checkParticipantCode(''))).toBe('Geben Sie einen Teilnehmercode ein.');
    expect(fails(checkPxPerCm('1000'))).toContain('von 10 bis 400');
  });

  it('has every study string in both languages, and none of the participant view\'s holds a digit', () => {
    expect(Object.keys(STUDY_STRINGS.de).sort()).toEqual(Object.keys(STUDY_STRINGS.en).sort());
    const participant = ['wait', 'dialLabel', 'dialThinner', 'dialHeavier', 'dialValueThinner', 'dialValueHeavier', 'dialValueMiddle',
      'confirm', 'answerThinner', 'answerHeavier', 'bodyLeft', 'bodyRight', 'turnLeft', 'turnRight', 'progress', 'breakTitle',
      'breakText', 'continue', 'finishedTitle', 'finishedText', 'leave', 'guardPrompt', 'guardSubmit', 'guardCancel', 'guardWrong',
      'participantRegion'];
    for (const language of ['en', 'de'] as const) {
      for (const key of participant) expect(STUDY_STRINGS[language][key], `${language} ${key}`).toMatch(/^[^\d{}]+$/);
    }
  });
});
