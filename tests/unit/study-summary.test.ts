/** The session summary against sessions worked out by hand: means, SDs, body perception
 * indices and perceived BMIs of adjustments, the pooling of blocks into conditions, the
 * mapping of single and pair answers onto the psychometric function, and the refusals. */
import { describe, expect, it } from 'vitest';
import { fitPsychometric } from '../../src/study/psychometric';
import type { Protocol } from '../../src/study/protocol';
import { meanAndSd, psychometricTrial, summarizeSession, type AdjustmentCondition, type ForcedChoiceCondition } from '../../src/study/summary';
import type { AdjustmentTrial, ForcedChoiceTrial, StudySession, TrialRecord } from '../../src/study/trialLog';

const T0 = Date.UTC(2026, 0, 5, 9, 0, 0);

function adjustment(blockIndex: number, trialIndex: number, finalPct: number, outcome: 'responded' | 'timed-out' = 'responded'): AdjustmentTrial {
  return {
    blockKind: 'adjustment', blockIndex, trialIndex, identity: 'own', view: 'front', outcome,
    responseTimeMs: outcome === 'responded' ? 9000 : null, startedAtMs: T0, endedAtMs: T0 + 9000, viewChanges: 0,
    startOffsetPct: -15, finalPct, trajectory: [{ tMs: 0, valuePct: -15 }, { tMs: 9000, valuePct: finalPct }],
  };
}

function single(blockIndex: number, trialIndex: number, stimulusPct: number, heavier: boolean): ForcedChoiceTrial {
  return {
    blockKind: 'forced-choice', blockIndex, trialIndex, identity: 'own', view: 'front', outcome: 'responded',
    responseTimeMs: 800, startedAtMs: T0, endedAtMs: T0 + 800, viewChanges: 0,
    display: 'single', stimulusPct, choice: heavier ? 'heavier' : 'thinner', alteredSide: null,
  };
}

/** `heavier` of `n` answers "heavier" at each level, in a fixed order. */
function singleBlock(blockIndex: number, counts: [number, number, number][]): ForcedChoiceTrial[] {
  const trials: ForcedChoiceTrial[] = [];
  for (const [stimulus, n, heavier] of counts) {
    for (let i = 0; i < n; i++) trials.push(single(blockIndex, trials.length, stimulus, i < heavier));
  }
  return trials;
}

function session(trials: TrialRecord[], extra: Partial<StudySession> = {}): StudySession {
  return {
    sessionId: 's-1', participantCode: 'P-001', protocolId: 'proto', protocolSha256: 'a'.repeat(64),
    appVersion: '0.1.0', bundleSha256: 'b'.repeat(64), startedAtMs: T0, endedAtMs: T0 + 600000, trials, ...extra,
  };
}

const NO_BOOTSTRAP = { psychometric: { resamples: 0 } };

describe('meanAndSd', () => {
  it('gives the sample SD, none for one value and nothing for none', () => {
    expect(meanAndSd([2, 4, 4, 4, 5, 5, 7, 9])).toEqual({ mean: 5, sd: Math.sqrt(32 / 7) });
    expect(meanAndSd([3])).toEqual({ mean: 3, sd: null });
    expect(meanAndSd([])).toBeNull();
  });
});

describe('summarizeSession: adjustment', () => {
  it('reports mean and SD of the chosen change, BPI and perceived BMI, leaving timed-out trials out', () => {
    const trials = [adjustment(0, 0, 10), adjustment(0, 1, 20), adjustment(0, 2, 99, 'timed-out'), adjustment(0, 3, 30)];
    const summary = summarizeSession(session(trials, { participantBmi: 20 }), NO_BOOTSTRAP);
    expect(summary.participantBmi).toBe(20);
    expect(summary.conditions).toHaveLength(1);
    const condition = summary.conditions[0] as AdjustmentCondition;
    expect(condition.kind).toBe('adjustment');
    expect(condition.answered).toBe(3);
    expect(condition.timedOut).toBe(1);
    // 10, 20, 30 % BMI: mean 20, SD 10; BPI = 100 + chosen; perceived BMI = 20 × (1 + c / 100).
    expect(condition.chosenPct!.mean).toBeCloseTo(20, 12);
    expect(condition.chosenPct!.sd).toBeCloseTo(10, 12);
    expect(condition.bpi!.mean).toBeCloseTo(120, 12);
    expect(condition.bpi!.sd).toBeCloseTo(10, 12);
    expect(condition.perceivedBmi!.mean).toBeCloseTo(24, 12);
    expect(condition.perceivedBmi!.sd).toBeCloseTo(2, 12);
    expect(condition.trials).toHaveLength(4);
  });

  it('takes the BMI from the options over the session, and reports no perceived BMI without one', () => {
    const trials = [adjustment(0, 0, -10), adjustment(0, 1, -20)];
    const withOption = summarizeSession(session(trials, { participantBmi: 20 }), { ...NO_BOOTSTRAP, participantBmi: 30 });
    expect((withOption.conditions[0] as AdjustmentCondition).perceivedBmi!.mean).toBeCloseTo(30 * 0.85, 12);
    const without = summarizeSession(session(trials), NO_BOOTSTRAP);
    expect(without.participantBmi).toBeNull();
    const condition = without.conditions[0] as AdjustmentCondition;
    expect(condition.perceivedBmi).toBeNull();
    expect(condition.bpi!.mean).toBeCloseTo(85, 12);
  });

  it('pools blocks of one condition, and separates them by instruction when the protocol is given', () => {
    const trials = [adjustment(0, 0, 4), adjustment(0, 1, 6), adjustment(2, 0, -20), adjustment(2, 1, -30)];
    const pooled = summarizeSession(session(trials), NO_BOOTSTRAP);
    expect(pooled.conditions).toHaveLength(1);
    expect(pooled.conditions[0].blocks).toEqual([0, 2]);
    expect((pooled.conditions[0] as AdjustmentCondition).chosenPct!.mean).toBeCloseTo(-10, 12);

    const block = (instruction: string) => ({
      kind: 'adjustment' as const, identity: 'own' as const, view: 'front' as const, instruction, repetitions: 2,
      startOffsetPct: { min: 5, max: 15, sides: 'both' as const }, dialRangePct: { min: -30, max: 30 },
    });
    const protocol: Protocol = {
      schema: 'tailorme-protocol/1', id: 'proto', title: 'Current and desired body',
      blocks: [block('Set the body to your current body.'), { ...block('unused') }, block('Set the body you would like to have.')],
    };
    const split = summarizeSession(session(trials), { ...NO_BOOTSTRAP, protocol });
    expect(split.conditions.map((c) => c.key.instruction)).toEqual(['Set the body to your current body.', 'Set the body you would like to have.']);
    expect((split.conditions[0] as AdjustmentCondition).chosenPct!.mean).toBeCloseTo(5, 12);
    expect((split.conditions[1] as AdjustmentCondition).chosenPct!.mean).toBeCloseTo(-25, 12);
  });
});

describe('summarizeSession: forced choice', () => {
  it('fits the single display at the change shown; symmetric answers put the PSE at their centre', () => {
    // 10 trials at each level; the proportions "heavier" are symmetric about +4 % BMI.
    const trials = singleBlock(1, [[-6, 10, 1], [0, 10, 3], [8, 10, 7], [14, 10, 9]]);
    const summary = summarizeSession(session(trials), NO_BOOTSTRAP);
    const condition = summary.conditions[0] as ForcedChoiceCondition;
    expect(condition.kind).toBe('forced-choice');
    expect(condition.key.display).toBe('single');
    expect(condition.stimulusAxis).toBe('shown');
    expect(condition.levels).toEqual([
      { stimulusPct: -6, n: 10, heavier: 1 }, { stimulusPct: 0, n: 10, heavier: 3 },
      { stimulusPct: 8, n: 10, heavier: 7 }, { stimulusPct: 14, n: 10, heavier: 9 },
    ]);
    expect(condition.fit.ok).toBe(true);
    if (!condition.fit.ok) return;
    expect(condition.fit.pse).toBeCloseTo(4, 2);
    expect(condition.fit.trials).toBe(40);
    expect(condition.fit.ci).toBeNull();
  });

  it('maps a pair display onto the midpoint: choosing the thinner body means the midpoint looks heavier', () => {
    const pair = (stimulusPct: number, alteredSide: 'left' | 'right', choice: 'left' | 'right'): ForcedChoiceTrial => ({
      ...single(0, 0, stimulusPct, true), display: 'pair', alteredSide, choice,
    });
    // +10 % on the left, she picks the right (the true, thinner body): midpoint +5, "heavier".
    expect(psychometricTrial(pair(10, 'left', 'right'))).toEqual({ stimulus: 5, heavier: true });
    // +10 % on the left, she picks it (the heavier body): midpoint +5, not "heavier".
    expect(psychometricTrial(pair(10, 'left', 'left'))).toEqual({ stimulus: 5, heavier: false });
    // −10 % on the right, she picks it (the thinner body): midpoint −5, "heavier".
    expect(psychometricTrial(pair(-10, 'right', 'right'))).toEqual({ stimulus: -5, heavier: true });
    // −10 % on the right, she picks the true (heavier) body: midpoint −5, not "heavier".
    expect(psychometricTrial(pair(-10, 'right', 'left'))).toEqual({ stimulus: -5, heavier: false });

    // A participant who sees herself 4 % heavier: at changes −4, 4, 12, 20 (midpoints −2, 2, 6, 10)
    // she picks the thinner body 1, 3, 7, 9 times of 10, symmetric about a midpoint of 4.
    const trials: ForcedChoiceTrial[] = [];
    for (const [change, thinner] of [[-4, 1], [4, 3], [12, 7], [20, 9]]) {
      for (let i = 0; i < 10; i++) {
        const alteredSide = i % 2 === 0 ? 'left' : 'right';
        const trueSide = alteredSide === 'left' ? 'right' : 'left';
        const thinnerSide = change > 0 ? trueSide : alteredSide;
        const heavierSide = thinnerSide === 'left' ? 'right' : 'left';
        trials.push({ ...pair(change, alteredSide, i < thinner ? thinnerSide : heavierSide), trialIndex: trials.length });
      }
    }
    const condition = summarizeSession(session(trials), NO_BOOTSTRAP).conditions[0] as ForcedChoiceCondition;
    expect(condition.stimulusAxis).toBe('midpoint');
    expect(condition.levels.map((l) => [l.stimulusPct, l.heavier])).toEqual([[-2, 1], [2, 3], [6, 7], [10, 9]]);
    expect(condition.fit.ok && condition.fit.pse).toBeCloseTo(4, 2);
  });

  it('gives the same fit as fitPsychometric on the answers, intervals included', () => {
    const trials = singleBlock(0, [[-10, 6, 0], [-5, 6, 1], [0, 6, 3], [5, 6, 4], [10, 6, 6]]);
    const options = { resamples: 40, seed: 7 };
    const condition = summarizeSession(session(trials), { psychometric: options }).conditions[0] as ForcedChoiceCondition;
    const direct = fitPsychometric(trials.map((t) => ({ stimulus: t.stimulusPct, heavier: t.choice === 'heavier' })), options);
    expect(condition.fit).toEqual(direct);
    expect(condition.fit.ok && condition.fit.ci?.resamples).toBe(40);
  });

  it('keeps timed-out trials out of the fit and says why a fit failed', () => {
    const trials: ForcedChoiceTrial[] = [
      ...singleBlock(0, [[-10, 5, 5], [10, 5, 5]]),
      { ...single(0, 10, 0, true), outcome: 'timed-out', responseTimeMs: null, choice: null },
    ];
    const condition = summarizeSession(session(trials), NO_BOOTSTRAP).conditions[0] as ForcedChoiceCondition;
    expect(condition.answered).toBe(10);
    expect(condition.timedOut).toBe(1);
    expect(condition.fit).toMatchObject({ ok: false, reason: 'all-same-response', trials: 10 });
  });

  it('keeps single and pair displays and identities apart', () => {
    const trials: TrialRecord[] = [
      single(0, 0, 5, true), { ...single(0, 1, 5, true), identity: 'other' },
      { ...single(1, 0, 5, true), display: 'pair', alteredSide: 'left', choice: 'left' },
    ];
    const summary = summarizeSession(session(trials), NO_BOOTSTRAP);
    expect(summary.conditions.map((c) => [c.key.identity, c.key.display])).toEqual([['own', 'single'], ['other', 'single'], ['own', 'pair']]);
  });
});

describe('summarizeSession: refusals', () => {
  it('names a BMI that is no BMI', () => {
    expect(() => summarizeSession(session([], { participantBmi: 0 }))).toThrow(/BMI 0 kg\/m² is not a BMI/);
    expect(() => summarizeSession(session([]), { participantBmi: Number.NaN })).toThrow(/not a BMI/);
  });

  it('carries the screen calibration from the session or the options, and names a bad one', () => {
    expect(summarizeSession(session([])).displayPxPerCm).toBeNull();
    expect(summarizeSession(session([], { displayPxPerCm: 38.5 })).displayPxPerCm).toBe(38.5);
    expect(summarizeSession(session([], { displayPxPerCm: 38.5 }), { displayPxPerCm: 41 }).displayPxPerCm).toBe(41);
    expect(() => summarizeSession(session([]), { displayPxPerCm: -2 })).toThrow(/screen calibration -2 px\/cm must be a positive number/);
  });

  it('names a protocol that is not the session\'s, or a block it lacks', () => {
    const protocol: Protocol = { schema: 'tailorme-protocol/1', id: 'other-proto', title: 'x', blocks: [] };
    expect(() => summarizeSession(session([]), { protocol })).toThrow(/"other-proto" is not the one this session ran \("proto"\)/);
    expect(() => summarizeSession(session([adjustment(3, 0, 1)]), { protocol: { ...protocol, id: 'proto' } }))
      .toThrow(/block 3 trial 0: the protocol "proto" has no block 3/);
  });

  it('names an answer that does not fit its display', () => {
    const wrong: ForcedChoiceTrial = { ...single(2, 4, 5, true), choice: 'left' };
    expect(() => summarizeSession(session([wrong]))).toThrow(/block 2 trial 4: a single display is answered "heavier" or "thinner", not "left"/);
    const noSide: ForcedChoiceTrial = { ...single(1, 0, 5, true), display: 'pair', choice: 'left', alteredSide: null };
    expect(() => summarizeSession(session([noSide]))).toThrow(/on which side the altered body stood/);
  });
});
