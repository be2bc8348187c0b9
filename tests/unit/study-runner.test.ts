import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { readFileSync } from 'node:fs';
import { parseProtocol, type Protocol } from '../../src/study/protocol';
import { constantStimulusTrials } from '../../src/study/staircase';
import { psychometricTrial } from '../../src/study/summary';
import { trialsCsv, type ForcedChoiceAnswer } from '../../src/study/trialLog';
import { SessionAborted, SessionRunner, systemClock, type TrialEvents, type TrialStage } from '../../src/ui/study/sessionRunner';
import {
  MAX_STAIRCASE_PRESENTATIONS, TrialPlan, alteredSides, answeredHeavier, startOffsets,
  type PlannedAdjustment, type PlannedForcedChoice, type PlannedTrial,
} from '../../src/ui/study/trialPlan';

function protocol(text: string): Protocol {
  const result = parseProtocol(text);
  if (!result.ok) throw new Error(JSON.stringify(result.errors));
  return result.protocol;
}

const shipped = (name: string): Protocol => protocol(readFileSync(`public/protocols/${name}.json`, 'utf8'));
const fixture = (): Protocol => protocol(readFileSync('tests/e2e/fixtures/short-protocol.json', 'utf8'));

function drain(plan: TrialPlan, answer: (trial: PlannedTrial) => 'heavier' | 'thinner' | 'left' | 'right' | null = () => 'heavier'): PlannedTrial[] {
  const trials: PlannedTrial[] = [];
  for (let guard = 0; !plan.finished && guard < 10_000; guard++) {
    if (plan.breakDue) plan.breakTaken();
    const trial = plan.current!;
    trials.push(trial);
    plan.answer(trial.kind === 'adjustment' ? { kind: 'adjustment' } : { kind: 'forced-choice', choice: answer(trial) });
  }
  return trials;
}

describe('trial plan', () => {
  it('plans every block of a protocol in order with the planned number of trials', () => {
    const p = fixture();
    const trials = drain(new TrialPlan(p, 7));
    expect(trials.map((t) => t.blockIndex)).toEqual([0, 0, 1, 1, 1, 1, 2, 2]);
    expect(trials.map((t) => t.trialIndex)).toEqual([0, 1, 0, 1, 2, 3, 0, 1]);
    expect(trials.map((t) => t.kind)).toEqual(['adjustment', 'adjustment', ...Array(6).fill('forced-choice')]);
    const shippedPlan = drain(new TrialPlan(shipped('constant-stimuli'), 1));
    expect(shippedPlan).toHaveLength(90 + 36);
  });

  it('takes constant stimuli in the order of the protocol\'s seed, each level its repetitions', () => {
    const p = shipped('constant-stimuli');
    const block = p.blocks[0];
    if (block.kind !== 'forced-choice' || block.stimuli.method !== 'constant') throw new Error('fixture');
    const trials = drain(new TrialPlan(p, 99)).filter((t) => t.blockIndex === 0) as PlannedForcedChoice[];
    expect(trials.map((t) => t.stimulusPct)).toEqual(constantStimulusTrials(block.stimuli.levelsPct, 10, block.stimuli.seed));
    expect(trials.every((t) => t.alteredSide === null)).toBe(true);
    const pair = drain(new TrialPlan(p, 99)).filter((t) => t.blockIndex === 1) as PlannedForcedChoice[];
    expect(pair.filter((t) => t.alteredSide === 'left')).toHaveLength(18);
    expect(pair.filter((t) => t.alteredSide === 'right')).toHaveLength(18);
  });

  it('draws start offsets within the range and on the sides the protocol allows, reproducibly', () => {
    const both = startOffsets({ min: 10, max: 30, sides: 'both' }, 400, 5);
    expect(both.every((x) => Math.abs(x) >= 10 && Math.abs(x) <= 30)).toBe(true);
    const heavier = both.filter((x) => x > 0).length;
    expect(heavier).toBeGreaterThan(160);
    expect(heavier).toBeLessThan(240);
    expect(startOffsets({ min: 5, max: 6, sides: 'above' }, 50, 5).every((x) => x >= 5 && x <= 6)).toBe(true);
    expect(startOffsets({ min: 5, max: 6, sides: 'below' }, 50, 5).every((x) => x <= -5 && x >= -6)).toBe(true);
    expect(startOffsets({ min: 10, max: 30, sides: 'both' }, 20, 5)).toEqual(both.slice(0, 20));
    const a = drain(new TrialPlan(shipped('adjustment'), 11)) as PlannedAdjustment[];
    const b = drain(new TrialPlan(shipped('adjustment'), 11)) as PlannedAdjustment[];
    const c = drain(new TrialPlan(shipped('adjustment'), 12)) as PlannedAdjustment[];
    expect(a.map((t) => t.startOffsetPct)).toEqual(b.map((t) => t.startOffsetPct));
    expect(a.map((t) => t.startOffsetPct)).not.toEqual(c.map((t) => t.startOffsetPct));
    // Blocks draw apart from one another: block 0 and 1 share their range but not their offsets.
    expect(a.filter((t) => t.blockIndex === 0).map((t) => t.startOffsetPct))
      .not.toEqual(a.filter((t) => t.blockIndex === 1).map((t) => t.startOffsetPct));
  });

  it('holds start offsets inside what the page can show', () => {
    const p = shipped('adjustment');
    const wide = { ...p, blocks: [{ ...p.blocks[0], startOffsetPct: { min: 35, max: 45, sides: 'both' as const },
      dialRangePct: { min: -50, max: 50 } }] } as Protocol;
    const trials = drain(new TrialPlan(wide, 4, { min: -30, max: 30 })) as PlannedAdjustment[];
    expect(trials.map((t) => Math.abs(t.startOffsetPct))).toEqual(Array(6).fill(30));
    expect(new Set(trials.map((t) => Math.sign(t.startOffsetPct))).size).toBe(2);
  });

  it('balances the altered side of a pair block', () => {
    const sides = alteredSides(9, 3);
    expect(sides.filter((s) => s === 'left')).toHaveLength(5);
    expect(new Set(alteredSides(40, 3).slice(0, 10)).size).toBe(2);
  });

  it('drives a staircase by the answers, and shows a timed-out level again', () => {
    const p = shipped('staircase');
    const block = p.blocks[0];
    if (block.kind !== 'forced-choice' || block.stimuli.method !== 'staircase') throw new Error('fixture');
    const plan = new TrialPlan({ ...p, blocks: [block] }, 1);
    const first = plan.current as PlannedForcedChoice;
    expect(first.stimulusPct).toBe(block.stimuli.startPct);
    plan.answer({ kind: 'forced-choice', choice: null });
    expect((plan.current as PlannedForcedChoice).stimulusPct).toBe(block.stimuli.startPct);
    expect(plan.current!.trialIndex).toBe(1);
    // An observer whose self lies at +4 % BMI: answers "heavier" above it.
    const trials = drain(plan, (t) => ((t as PlannedForcedChoice).stimulusPct > 4 ? 'heavier' : 'thinner')) as PlannedForcedChoice[];
    const levels = trials.map((t) => t.stimulusPct);
    expect(Math.min(...levels.slice(-6))).toBeGreaterThanOrEqual(4 - block.stimuli.stepsPct[0]);
    expect(Math.max(...levels.slice(-6))).toBeLessThanOrEqual(4 + block.stimuli.stepsPct[0]);
    expect(plan.finished).toBe(true);
  });

  it('drives a pair staircase the same way, and never shows two true bodies', () => {
    const p = shipped('staircase');
    const block = p.blocks[0];
    if (block.kind !== 'forced-choice' || block.stimuli.method !== 'staircase') throw new Error('fixture');
    const pair = { ...block, display: 'pair' as const };
    // She sees herself 4 % heavier than she is: of the true body (0) and the altered one (s) she
    // takes the one nearer +4 %. Read at the pair's midpoint that is a PSE of 4, so the track
    // settles about s = 8.
    const trials = drain(new TrialPlan({ ...p, blocks: [pair] }, 2), (t) => {
      const trial = t as PlannedForcedChoice;
      const takesAltered = Math.abs(trial.stimulusPct - 4) < 4;
      const other = trial.alteredSide === 'left' ? 'right' : 'left';
      return takesAltered ? trial.alteredSide! : other;
    }) as PlannedForcedChoice[];
    expect(trials.every((t) => t.stimulusPct !== 0)).toBe(true);
    const late = trials.slice(-6).map((t) => t.stimulusPct);
    const step = block.stimuli.stepsPct.at(-1)!;
    for (const x of late) expect(Math.abs(x - 8)).toBeLessThanOrEqual(2 * step);
  });

  it('ends a staircase block when the participant stops answering', () => {
    const p = shipped('staircase');
    const plan = new TrialPlan({ ...p, blocks: [p.blocks[0]] }, 1);
    expect(drain(plan, () => null)).toHaveLength(MAX_STAIRCASE_PRESENTATIONS);
  });

  it('reads a pair answer as the summary does: "heavier" when she took the thinner body for herself', () => {
    const block = fixture().blocks[2];
    if (block.kind !== 'forced-choice') throw new Error('fixture');
    const trial = (stimulusPct: number): PlannedForcedChoice =>
      ({ kind: 'forced-choice', blockIndex: 2, trialIndex: 0, block, stimulusPct, alteredSide: 'left' });
    // The altered body stands left: at +10 it is the heavier one, at -10 the thinner one.
    expect(answeredHeavier(trial(10), 'left')).toBe(false);
    expect(answeredHeavier(trial(10), 'right')).toBe(true);
    expect(answeredHeavier(trial(-10), 'left')).toBe(true);
    expect(answeredHeavier(trial(-10), 'right')).toBe(false);
    for (const s of [10, -10]) {
      for (const choice of ['left', 'right'] as const) {
        const t = { ...trial(s), alteredSide: 'left' as const };
        const record = { blockKind: 'forced-choice' as const, display: 'pair' as const, stimulusPct: s, choice, alteredSide: 'left' as const,
          outcome: 'responded' as const, blockIndex: 2, trialIndex: 0, identity: 'own' as const, view: 'side' as const,
          responseTimeMs: 1, startedAtMs: 0, endedAtMs: 1, viewChanges: 0 };
        expect(answeredHeavier(t, choice)).toBe(psychometricTrial(record)!.heavier);
      }
    }
  });

  it('puts a break after every breakAfterTrials trials of a block, never at its end', () => {
    const p = shipped('adjustment');
    const plan = new TrialPlan(p, 3);
    const breaks: string[] = [];
    while (!plan.finished) {
      if (plan.breakDue) {
        breaks.push(`${plan.current!.blockIndex}:${plan.current!.trialIndex}`);
        plan.breakTaken();
      }
      plan.answer({ kind: 'adjustment' });
    }
    // Block 2 has 4 trials and a break after 2: one break, before its third trial.
    expect(breaks).toEqual(['2:2']);
  });
});

const INFO = {
  sessionId: 's1', participantCode: 'P-01', protocolId: 'short', protocolSha256: 'a'.repeat(64),
  appVersion: '0.1.0', bundleSha256: 'b'.repeat(64),
};

/** A stage that answers each task after `delayMs`, turning the dial on the way. */
class ScriptedStage implements TrialStage {
  rests = 0;
  constructor(private readonly delayMs: (trial: PlannedTrial) => number) {}
  rest(): Promise<void> {
    this.rests++;
    return Promise.resolve();
  }
  adjust(trial: PlannedAdjustment, events: TrialEvents, signal: AbortSignal): Promise<void> {
    events.shown();
    return new Promise((resolve) => {
      setTimeout(() => events.dialMoved(trial.startOffsetPct / 2), 100);
      setTimeout(() => events.viewChanged(), 150);
      setTimeout(() => events.dialMoved(1.5), 200);
      const done = setTimeout(resolve, this.delayMs(trial));
      signal.addEventListener('abort', () => clearTimeout(done));
    });
  }
  choose(trial: PlannedForcedChoice, events: TrialEvents, signal: AbortSignal): Promise<ForcedChoiceAnswer> {
    events.shown();
    return new Promise((resolve) => {
      const answer: ForcedChoiceAnswer = trial.block.display === 'pair' ? 'right' : 'thinner';
      const done = setTimeout(() => resolve(answer), this.delayMs(trial));
      signal.addEventListener('abort', () => clearTimeout(done));
    });
  }
}

describe('session runner (fake clock)', () => {
  beforeEach(() => {
    vi.useFakeTimers();
    vi.setSystemTime(Date.UTC(2026, 11, 24, 9, 0, 0));
  });
  afterEach(() => vi.useRealTimers());

  it('records every trial with its times, answer, trajectory and view changes', async () => {
    const p = fixture();
    const runner = new SessionRunner(new TrialPlan(p, 42), INFO, new ScriptedStage(() => 800), systemClock);
    const done = runner.run();
    await vi.runAllTimersAsync();
    const session = await done;
    expect(session.trials).toHaveLength(8);
    expect(session.endedAtMs).not.toBeNull();
    const [adjust] = session.trials;
    if (adjust.blockKind !== 'adjustment') throw new Error('first trial is an adjustment');
    expect(adjust.outcome).toBe('responded');
    expect(adjust.responseTimeMs).toBe(800);
    expect(adjust.finalPct).toBe(1.5);
    expect(adjust.viewChanges).toBe(1);
    expect(adjust.trajectory).toEqual([
      { tMs: 0, valuePct: adjust.startOffsetPct }, { tMs: 100, valuePct: adjust.startOffsetPct / 2 }, { tMs: 200, valuePct: 1.5 },
    ]);
    expect(adjust.endedAtMs - adjust.startedAtMs).toBe(800);
    const single = session.trials[2];
    const pair = session.trials[6];
    if (single.blockKind !== 'forced-choice' || pair.blockKind !== 'forced-choice') throw new Error('forced choices follow');
    expect(single.choice).toBe('thinner');
    expect(single.alteredSide).toBeNull();
    expect(pair.choice).toBe('right');
    expect(pair.alteredSide === 'left' || pair.alteredSide === 'right').toBe(true);
    const csv = trialsCsv(session).trim().split('\r\n');
    expect(csv).toHaveLength(9);
  });

  it('times a trial out at its block\'s limit, from the moment the stimulus is shown', async () => {
    const p = fixture();
    // The fixture's single block allows 8 s; this participant needs 9 s for its third trial.
    const stage = new ScriptedStage((t) => (t.blockIndex === 1 && t.trialIndex === 2 ? 9000 : 500));
    const runner = new SessionRunner(new TrialPlan(p, 42), INFO, stage, systemClock);
    const done = runner.run();
    await vi.runAllTimersAsync();
    const session = await done;
    const late = session.trials.find((t) => t.blockIndex === 1 && t.trialIndex === 2)!;
    expect(late.outcome).toBe('timed-out');
    expect(late.responseTimeMs).toBeNull();
    expect(late.blockKind === 'forced-choice' && late.choice).toBeNull();
    expect(late.endedAtMs - late.startedAtMs).toBe(8000);
    expect(session.trials.filter((t) => t.outcome === 'timed-out')).toHaveLength(1);
  });

  it('stops at once when broken off, keeping the trials done', async () => {
    const runner = new SessionRunner(new TrialPlan(fixture(), 42), INFO, new ScriptedStage(() => 1000), systemClock);
    const done = runner.run();
    await vi.advanceTimersByTimeAsync(2500);
    runner.abort();
    await expect(done).rejects.toBeInstanceOf(SessionAborted);
    expect(runner.session.trials).toHaveLength(2);
    expect(runner.session.endedAtMs).toBeNull();
  });

  it('shows the rest screen where the protocol puts a break', async () => {
    const stage = new ScriptedStage(() => 10);
    const runner = new SessionRunner(new TrialPlan(shipped('adjustment'), 1), INFO, stage, systemClock);
    const done = runner.run();
    await vi.runAllTimersAsync();
    expect((await done).trials).toHaveLength(16);
    expect(stage.rests).toBe(1);
  });
});
