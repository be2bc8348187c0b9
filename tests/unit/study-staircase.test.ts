import { describe, expect, it } from 'vitest';
import { sigmoidQuantile } from '../../src/study/psychometric';
import { SimulatedObserver } from '../../src/study/simulatedObserver';
import { Staircase, constantStimulusTrials, staircaseTarget, type StaircaseOptions } from '../../src/study/staircase';

const BASE: StaircaseOptions = { start: 20, down: 2, steps: [8, 4, 2], min: -30, max: 30, maxReversals: 14 };

function run(staircase: Staircase, answer: (stimulus: number) => boolean): Staircase {
  while (!staircase.done) staircase.respond(answer(staircase.next()));
  return staircase;
}

describe('transformed up-down staircase', () => {
  it('settles where P("heavier") meets the rule\'s target: 50 %, 70.7 %, 79.4 %', () => {
    const pse = 2;
    const jnd = 5;
    for (const down of [1, 2, 3] as const) {
      const estimates: number[] = [];
      for (let s = 0; s < 200; s++) {
        const observer = new SimulatedObserver({ pse, jnd, lapse: 0, seed: 1000 * down + s });
        const estimate = run(new Staircase({ ...BASE, down }), (x) => observer.respond(x)).estimate(4);
        estimates.push(estimate!);
      }
      const mean = estimates.reduce((a, b) => a + b, 0) / estimates.length;
      const observer = new SimulatedObserver({ pse, jnd, lapse: 0, seed: 0 });
      const targetStimulus = pse + observer.parameters.sigma * sigmoidQuantile('gaussian', staircaseTarget(down));
      expect(Math.abs(mean - targetStimulus)).toBeLessThan(1);
    }
    expect(staircaseTarget(2)).toBeCloseTo(0.7071, 4);
    expect(staircaseTarget(3)).toBeCloseTo(0.7937, 4);
  });

  it('keeps every stimulus inside its bounds', () => {
    // Always "thinner": the track climbs to the top and stays there.
    const climbing = run(new Staircase({ ...BASE, start: 0, maxReversals: undefined, maxTrials: 30 }), () => false);
    expect(climbing.history.map((t) => t.stimulus).slice(-5)).toEqual([30, 30, 30, 30, 30]);
    const falling = run(new Staircase({ ...BASE, down: 1, start: 0, maxReversals: undefined, maxTrials: 30 }), () => true);
    expect(falling.history.at(-1)!.stimulus).toBe(-30);
    for (let s = 0; s < 50; s++) {
      const observer = new SimulatedObserver({ pse: 25, jnd: 8, lapse: 0.1, seed: s });
      const track = run(new Staircase({ ...BASE, min: -10, max: 28, start: 0, maxTrials: 80 }), (x) => observer.respond(x));
      for (const { stimulus } of track.history) expect(stimulus >= -10 && stimulus <= 28).toBe(true);
    }
  });

  it('stops by its rule: reversals or trials, whichever comes first', () => {
    const observer = new SimulatedObserver({ pse: 0, jnd: 5, lapse: 0, seed: 5 });
    const byReversals = run(new Staircase({ ...BASE, maxReversals: 8 }), (x) => observer.respond(x));
    expect(byReversals.reversals).toBe(8);
    expect(byReversals.history.filter((t) => t.reversal).length).toBe(8);
    expect(byReversals.history.at(-1)!.reversal).toBe(true);
    expect(() => byReversals.next()).toThrow();
    expect(() => byReversals.respond(true)).toThrow();
    const byTrials = run(new Staircase({ ...BASE, maxReversals: 1000, maxTrials: 25 }), (x) => observer.respond(x));
    expect(byTrials.history.length).toBe(25);
    expect(byTrials.reversals).toBeLessThan(1000);
  });

  it('follows k-down-1-up and shrinks the step after each reversal', () => {
    const track = new Staircase({ ...BASE, start: 10 });
    // 2 down by 8; the turn at −6 is taken with 4, the turn at 2 with 2, the last step kept.
    const answers = [true, true, true, true, false, false, true, true, false];
    for (const heavier of answers) track.respond(heavier);
    expect(track.history.map((t) => t.stimulus)).toEqual([10, 10, 2, 2, -6, -2, 2, 2, 0]);
    expect(track.history.map((t) => t.reversal)).toEqual([false, false, false, false, true, false, false, true, true]);
    expect(track.reversalPoints).toEqual([-6, 2, 0]);
    expect(track.step).toBe(2);
    expect(track.next()).toBe(2);
    expect(track.estimate(1)).toBe(1);
    expect(new Staircase(BASE).estimate()).toBeNull();
  });

  it('refuses options it cannot run', () => {
    expect(() => new Staircase({ ...BASE, start: 40 })).toThrow(RangeError);
    expect(() => new Staircase({ ...BASE, min: 5, max: 5 })).toThrow(RangeError);
    expect(() => new Staircase({ ...BASE, steps: [] })).toThrow(RangeError);
    expect(() => new Staircase({ ...BASE, steps: [4, 0] })).toThrow(RangeError);
    expect(() => new Staircase({ ...BASE, maxReversals: undefined })).toThrow(RangeError);
  });
});

describe('method of constant stimuli', () => {
  const levels = [-20, -15, -10, -5, 0, 5, 10, 15, 20];

  it('holds each level exactly `repetitions` times', () => {
    const trials = constantStimulusTrials(levels, 7, 42);
    expect(trials.length).toBe(63);
    for (const level of levels) expect(trials.filter((x) => x === level).length).toBe(7);
  });

  it('is deterministic for a seed and shuffled differently for another', () => {
    const a = constantStimulusTrials(levels, 5, 42);
    expect(constantStimulusTrials(levels, 5, 42)).toEqual(a);
    expect(constantStimulusTrials(levels, 5, 43)).not.toEqual(a);
    const sorted = Array.from({ length: 5 }, () => levels).flat();
    expect(a).not.toEqual(sorted);
  });

  it('refuses an empty or fractional design', () => {
    expect(() => constantStimulusTrials([], 3, 1)).toThrow(RangeError);
    expect(() => constantStimulusTrials(levels, 0, 1)).toThrow(RangeError);
    expect(() => constantStimulusTrials(levels, 2.5, 1)).toThrow(RangeError);
  });
});

describe('simulated observer', () => {
  it('answers by its psychometric function, reproducibly for a seed', () => {
    const make = (seed: number) => new SimulatedObserver({ pse: 3, jnd: 5, lapse: 0.04, seed });
    const stimuli = Array.from({ length: 4000 }, (_, i) => (i % 2 === 0 ? 3 : 13));
    const a = stimuli.map((x) => make(1).respond(x));
    const observer = make(1);
    const answers = stimuli.map((x) => observer.respond(x));
    expect(stimuli.map((x) => make(1).respond(x))).toEqual(a);
    expect(observer.probabilityHeavier(3)).toBeCloseTo(0.5, 6);
    const share = (level: number) => answers.filter((h, i) => stimuli[i] === level && h).length / 2000;
    expect(Math.abs(share(3) - 0.5)).toBeLessThan(0.04);
    expect(Math.abs(share(13) - observer.probabilityHeavier(13))).toBeLessThan(0.04);
    // At PSE + JND the lapse-free function is at 75 %.
    expect(observer.probabilityHeavier(8)).toBeCloseTo(0.02 + 0.96 * 0.75, 6);
  });
});
