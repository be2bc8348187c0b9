/** Runs a study session: trial after trial of the plan on a stage (the participant view), each
 * recorded as a TrialRecord with its times, its answer or its timeout, the dial's trajectory and
 * the view changes. The stage shows and asks; the runner keeps the clock, the time limits and
 * the log, so the page's parts can be tested apart and the log has one writer. */
import type { StudySession, SessionInfo, TrialRecord, TrajectoryPoint, ForcedChoiceAnswer } from '../../study/trialLog';
import { t } from '../i18n';
import type { TrialPlan, PlannedAdjustment, PlannedForcedChoice, PlannedTrial } from './trialPlan';

/** Time, and timers, as the runner sees them (the page's, or a test's fake clock). */
export interface StudyClock {
  /** Epoch milliseconds. */
  now(): number;
  setTimeout(callback: () => void, ms: number): unknown;
  clearTimeout(handle: unknown): void;
}

export const systemClock: StudyClock = {
  now: () => Date.now(),
  setTimeout: (callback, ms) => globalThis.setTimeout(callback, ms),
  clearTimeout: (handle) => globalThis.clearTimeout(handle as ReturnType<typeof setTimeout>),
};

/** What the stage tells the runner while a trial is on screen. */
export interface TrialEvents {
  /** The stimulus is on screen: the trial's clock and time limit start now. */
  shown(): void;
  /** The participant turned or switched the view. */
  viewChanged(): void;
  /** The dial moved to this value (% BMI from the condition's body). */
  dialMoved(valuePct: number): void;
}

/** The participant view as the runner drives it. Each task resolves with the answer, and stops
 * asking (removes its controls) once `signal` aborts: time ran out or the session was left. */
export interface TrialStage {
  /** The rest screen; resolves when the participant goes on. */
  rest(signal: AbortSignal): Promise<void>;
  /** An adjustment: resolves once she confirms; the dial's moves come through `events`. */
  adjust(trial: PlannedAdjustment, events: TrialEvents, signal: AbortSignal): Promise<void>;
  /** A forced choice: resolves with her answer. */
  choose(trial: PlannedForcedChoice, events: TrialEvents, signal: AbortSignal): Promise<ForcedChoiceAnswer>;
}

/** Records one trial as it runs. */
class TrialRecording {
  startedAtMs: number | null = null;
  viewChanges = 0;
  trajectory: TrajectoryPoint[] = [];
  dialPct: number;

  constructor(private readonly clock: StudyClock, readonly trial: PlannedTrial, private readonly onShown: () => void) {
    this.dialPct = trial.kind === 'adjustment' ? trial.startOffsetPct : 0;
  }

  readonly events: TrialEvents = {
    shown: () => {
      if (this.startedAtMs !== null) return;
      this.startedAtMs = this.clock.now();
      if (this.trial.kind === 'adjustment') this.trajectory.push({ tMs: 0, valuePct: this.dialPct });
      this.onShown();
    },
    viewChanged: () => {
      this.viewChanges++;
    },
    dialMoved: (valuePct) => {
      if (!Number.isFinite(valuePct) || valuePct === this.dialPct) return;
      this.dialPct = valuePct;
      const started = this.startedAtMs ?? this.clock.now();
      this.trajectory.push({ tMs: this.clock.now() - started, valuePct });
    },
  };

  record(outcome: 'responded' | 'timed-out', choice: ForcedChoiceAnswer | null): TrialRecord {
    const endedAtMs = this.clock.now();
    const startedAtMs = this.startedAtMs ?? endedAtMs;
    const { trial } = this;
    const base = {
      blockIndex: trial.blockIndex, trialIndex: trial.trialIndex, identity: trial.block.identity, view: trial.block.view,
      outcome, responseTimeMs: outcome === 'responded' ? endedAtMs - startedAtMs : null, startedAtMs, endedAtMs,
      viewChanges: this.viewChanges,
    };
    if (trial.kind === 'adjustment') {
      return { ...base, blockKind: 'adjustment', startOffsetPct: trial.startOffsetPct, finalPct: this.dialPct,
        trajectory: this.trajectory.slice() };
    }
    return { ...base, blockKind: 'forced-choice', display: trial.block.display, stimulusPct: trial.stimulusPct,
      choice: outcome === 'responded' ? choice : null, alteredSide: trial.alteredSide };
  }
}

/** The time limit of a trial's block, in ms; null for none. */
export function timeLimitMs(trial: PlannedTrial): number | null {
  const seconds = trial.kind === 'adjustment' ? trial.block.timeLimitS : trial.block.responseTimeLimitS;
  return seconds === undefined ? null : seconds * 1000;
}

export class SessionAborted extends Error {
  constructor() {
    super(t('study.sessionAborted'));
  }
}

/** One session: `run` goes through every trial; `abort` breaks it off (the trials so far stay
 * in `session`, its end time stays null). */
export class SessionRunner {
  readonly session: StudySession;
  readonly plan: TrialPlan;
  private readonly stopped = new AbortController();
  /** Called after each trial is recorded (progress, autosave). */
  onTrial: (record: TrialRecord, plan: TrialPlan) => void = () => {};

  constructor(plan: TrialPlan, info: SessionInfo, private readonly stage: TrialStage, private readonly clock: StudyClock = systemClock) {
    this.plan = plan;
    this.session = { ...info, startedAtMs: clock.now(), endedAtMs: null, trials: [] };
  }

  get aborted(): boolean {
    return this.stopped.signal.aborted;
  }

  abort(): void {
    this.stopped.abort();
  }

  /** Runs every trial left; resolves with the finished session, or rejects with SessionAborted. */
  async run(): Promise<StudySession> {
    while (!this.plan.finished) {
      this.throwIfAborted();
      if (this.plan.breakDue) {
        await this.untilAborted(this.stage.rest(this.stopped.signal));
        this.plan.breakTaken();
        continue;
      }
      const trial = this.plan.current as PlannedTrial;
      const record = await this.runTrial(trial);
      this.session.trials.push(record);
      this.plan.answer(trial.kind === 'adjustment' ? { kind: 'adjustment' }
        : { kind: 'forced-choice', choice: record.blockKind === 'forced-choice' ? record.choice : null });
      this.onTrial(record, this.plan);
    }
    this.session.endedAtMs = this.clock.now();
    return this.session;
  }

  private async runTrial(trial: PlannedTrial): Promise<TrialRecord> {
    const trialStop = new AbortController();
    const stopTrial = (): void => trialStop.abort();
    this.stopped.signal.addEventListener('abort', stopTrial);
    let timer: unknown = null;
    let timedOut: () => void = () => {};
    const deadline = new Promise<null>((resolve) => {
      timedOut = () => resolve(null);
    });
    const limit = timeLimitMs(trial);
    const recording = new TrialRecording(this.clock, trial, () => {
      if (limit !== null) timer = this.clock.setTimeout(timedOut, limit);
    });
    try {
      const answer: Promise<ForcedChoiceAnswer | 'confirmed'> = trial.kind === 'adjustment'
        ? this.stage.adjust(trial, recording.events, trialStop.signal).then(() => 'confirmed' as const)
        : this.stage.choose(trial, recording.events, trialStop.signal);
      const result = await this.untilAborted(Promise.race([answer, deadline]));
      if (result === null) return recording.record('timed-out', null);
      return recording.record('responded', result === 'confirmed' ? null : result);
    } finally {
      if (timer !== null) this.clock.clearTimeout(timer);
      trialStop.abort();
      this.stopped.signal.removeEventListener('abort', stopTrial);
    }
  }

  private throwIfAborted(): void {
    if (this.stopped.signal.aborted) throw new SessionAborted();
  }

  /** The promise's value, or SessionAborted as soon as the session is broken off. */
  private untilAborted<T>(promise: Promise<T>): Promise<T> {
    this.throwIfAborted();
    return new Promise<T>((resolve, reject) => {
      const onAbort = (): void => reject(new SessionAborted());
      this.stopped.signal.addEventListener('abort', onAbort, { once: true });
      promise.then((value) => {
        this.stopped.signal.removeEventListener('abort', onAbort);
        if (this.stopped.signal.aborted) reject(new SessionAborted());
        else resolve(value);
      }, (error: unknown) => {
        this.stopped.signal.removeEventListener('abort', onAbort);
        reject(error instanceof Error ? error : new Error(String(error)));
      });
    });
  }
}
