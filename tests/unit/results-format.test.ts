/** The results' numbers with their units in both languages: signs with a true minus, the
 * decimal comma in German, "mean ± SD" that says when one answer gives no SD, and the plots'
 * text alternatives built from the same numbers. */
import { afterEach, describe, expect, it } from 'vitest';
import { setLanguage } from '../../src/ui/i18n';
import { conditionName, kgm2, meanSd, pct, pctBmi, pctBmiSize, signed } from '../../src/ui/study/results/format';
import { psychometricLabel } from '../../src/ui/study/results/psychometricPlot';
import { trajectoryLabel } from '../../src/ui/study/results/trajectoryPlot';
import type { ForcedChoiceCondition } from '../../src/study/summary';
import type { AdjustmentTrial } from '../../src/study/trialLog';

afterEach(() => setLanguage('en'));

const fitted: ForcedChoiceCondition = {
  kind: 'forced-choice', blocks: [0], answered: 60, timedOut: 0, stimulusAxis: 'shown', levels: [],
  key: { blockKind: 'forced-choice', identity: 'own', view: 'side', display: 'pair', instruction: null },
  fit: {
    ok: true, shape: 'gaussian', pse: -2.345, sigma: 5, lapse: 0.02, jnd: 3.37, jndDefinition: '', logLikelihood: -30,
    ci: { pse: [-4.5, -0.26], jnd: [2.1, 5.05], level: 0.95, resamples: 300 }, converged: true, trials: 60, levels: 6,
  },
};

describe('results formatting', () => {
  it('signs changes with a true minus and leaves zero unsigned', () => {
    expect(signed(4.24)).toBe('+4.2');
    expect(signed(-3.06)).toBe('−3.1');
    expect(signed(-0.04)).toBe('0');
    expect(pctBmi(-12.5)).toBe('−12.5 % BMI');
    expect(pctBmiSize(2.25, 2)).toBe('2.25 % BMI');
    expect(kgm2(21.456)).toBe('21.5 kg/m²');
  });

  it('writes the decimal comma in German', () => {
    setLanguage('de');
    expect(pctBmi(4.25, 2)).toBe('+4,25 % BMI');
    expect(pct(104.2)).toBe('104,2 %');
    expect(meanSd({ mean: 22.88, sd: 1.32 }, kgm2, kgm2)).toBe('22,9 kg/m² ± 1,3 kg/m²');
    expect(conditionName(fitted.key)).toBe('Zwangswahlaufgabe · eigener Körper · Seitenansicht · zwei Körper nebeneinander');
  });

  it('says when there is no SD or no answer at all', () => {
    expect(meanSd({ mean: 4, sd: null }, pctBmi, pctBmiSize)).toBe('+4 % BMI (SD needs two answers)');
    expect(meanSd(null, pctBmi, pctBmiSize)).toBe('no answers');
  });

  it('gives the psychometric plot a text alternative with the PSE, its interval and the JND', () => {
    expect(psychometricLabel(fitted)).toBe('Psychometric function: PSE −2.3 % BMI (95 % CI −4.5 to −0.3 % BMI), JND 3.4 % BMI; 60 trials at 6 levels.');
    const failed: ForcedChoiceCondition = {
      ...fitted, answered: 8, levels: [{ stimulusPct: 5, n: 8, heavier: 8 }], fit: { ok: false, reason: 'too-few-trials', detail: '', trials: 8 },
    };
    expect(psychometricLabel(failed)).toBe('No function fitted (8 trials, stimulus levels: 1): 8 answered trials are too few for a fit.');
    setLanguage('de');
    expect(psychometricLabel(fitted)).toBe('Psychometrische Funktion: PSE −2,3 % BMI (95-%-KI −4,5 bis −0,3 % BMI), JND 3,4 % BMI; 60 Durchgänge auf 6 Stufen.');
  });

  it('gives the trajectory plot a text alternative with the longest trial and the range of final values', () => {
    const trial = (finalPct: number, endMs: number): AdjustmentTrial => ({
      blockKind: 'adjustment', blockIndex: 0, trialIndex: 0, identity: 'own', view: 'front', outcome: 'responded',
      responseTimeMs: endMs, startedAtMs: 0, endedAtMs: endMs, viewChanges: 0, startOffsetPct: 10, finalPct,
      trajectory: [{ tMs: 0, valuePct: 10 }, { tMs: endMs, valuePct: finalPct }],
    });
    expect(trajectoryLabel([trial(-5, 8000), trial(3.25, 14500)])).toBe('2 dial trajectories over up to 14.5 s; final values from −5 to +3.3 % BMI.');
    expect(trajectoryLabel([])).toBe('No dial movements were recorded.');
  });
});
