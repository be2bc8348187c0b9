/** What a study session found, per condition, for the clinician's results view and the report.
 *
 * A condition is one cell of the design: block kind × identity × view × instruction (the
 * adjustment's instruction or the forced choice's question, known when the protocol is given),
 * and for forced choice the display too, since a single body and a pair ask different things.
 * Blocks of the same condition are pooled; trials that timed out are counted but not used.
 *
 * Adjustment: the chosen body change (% BMI) as mean and sample SD, and the body perception
 * index BPI = perceived / actual × 100 with perceived BMI = actual × (1 + chosen / 100), so
 * BPI = 100 + chosen; it is reported beside the participant's own BMI, which it depends on
 * (Smeets et al. 1998).
 *
 * Forced choice: the psychometric fit (PSE, JND with bootstrap intervals, lapse rate) or the
 * reason no function could be fitted. A single display answers "is this body heavier than
 * you?" at the change shown. A pair display ("which one is you?", the true body beside one
 * changed by s) is a judgement of where her own body lies against the midpoint s / 2 of the
 * two: choosing the thinner body says the midpoint looks heavier than she is. Its trials enter
 * the fit at the midpoint with that answer, so its PSE reads in the same units as the single
 * display's. */
import { fitPsychometric, type PsychometricOptions, type PsychometricResult, type PsychometricTrial } from './psychometric';
import type { ForcedChoiceDisplay, Identity, Protocol, View } from './protocol';
import type { AdjustmentTrial, ForcedChoiceTrial, StudySession, TrialRecord } from './trialLog';

/** BMIs outside this range are typing errors, not people (kg/m²). */
export const PARTICIPANT_BMI_RANGE = { min: 8, max: 120 } as const;

export interface ConditionKey {
  blockKind: TrialRecord['blockKind'];
  identity: Identity;
  view: View;
  /** Forced choice only. */
  display: ForcedChoiceDisplay | null;
  /** The block's instruction or question; null when the protocol was not given. */
  instruction: string | null;
}

export interface MeanAndSd {
  mean: number;
  /** Sample SD (n − 1); null with one answer. */
  sd: number | null;
}

interface ConditionBase {
  key: ConditionKey;
  /** Indices of the blocks pooled into this condition, ascending. */
  blocks: number[];
  /** Trials answered (used), and trials that timed out (not used). */
  answered: number;
  timedOut: number;
}

export interface AdjustmentCondition extends ConditionBase {
  kind: 'adjustment';
  /** The chosen change in % BMI; null when no trial was answered. */
  chosenPct: MeanAndSd | null;
  /** Body perception index in %; null when no trial was answered. */
  bpi: MeanAndSd | null;
  /** The chosen body's BMI in kg/m²; null without the participant's BMI or an answer. */
  perceivedBmi: MeanAndSd | null;
  /** Every trial of the condition, timed-out ones included, for the trajectories. */
  trials: AdjustmentTrial[];
}

/** The answers at one stimulus level, for the plot. */
export interface ResponseLevel {
  /** % BMI on the fit's axis (the change shown, or the pair's midpoint). */
  stimulusPct: number;
  n: number;
  heavier: number;
}

export interface ForcedChoiceCondition extends ConditionBase {
  kind: 'forced-choice';
  /** `shown`: the change of the single body; `midpoint`: half the change of the pair's altered body. */
  stimulusAxis: 'shown' | 'midpoint';
  levels: ResponseLevel[];
  fit: PsychometricResult;
}

export type ConditionSummary = AdjustmentCondition | ForcedChoiceCondition;

export interface SessionSummary {
  sessionId: string;
  participantCode: string;
  /** kg/m², or null when it was not entered. */
  participantBmi: number | null;
  displayPxPerCm: number | null;
  /** In the order each condition first appears in the session. */
  conditions: ConditionSummary[];
}

export interface SummaryOptions {
  /** The participant's BMI in kg/m²; overrides the session's own field. */
  participantBmi?: number;
  /** The screen's calibration in CSS px per cm; overrides the session's own field. */
  displayPxPerCm?: number;
  /** The session's protocol: names each block's instruction or question. Its id must match. */
  protocol?: Protocol;
  /** Passed to fitPsychometric (shape, lapse bound, bootstrap resamples and seed). */
  psychometric?: PsychometricOptions;
}

function where(trial: TrialRecord): string {
  return `block ${trial.blockIndex} trial ${trial.trialIndex}`;
}

/** Mean and sample SD; null for no values. */
export function meanAndSd(values: readonly number[]): MeanAndSd | null {
  if (values.length === 0) return null;
  const mean = values.reduce((sum, v) => sum + v, 0) / values.length;
  if (values.length < 2) return { mean, sd: null };
  const squares = values.reduce((sum, v) => sum + (v - mean) ** 2, 0);
  return { mean, sd: Math.sqrt(squares / (values.length - 1)) };
}

/** Body perception index (%) of a chosen change in % BMI: perceived / actual BMI × 100. */
export function bodyPerceptionIndex(chosenPct: number): number {
  return 100 + chosenPct;
}

/** The BMI (kg/m²) of a body changed by `changePct` % of `bmi`. */
export function changedBmi(bmi: number, changePct: number): number {
  return bmi * (1 + changePct / 100);
}

function checkedBmi(bmi: number | undefined): number | null {
  if (bmi === undefined) return null;
  const { min, max } = PARTICIPANT_BMI_RANGE;
  if (!Number.isFinite(bmi) || bmi < min || bmi > max) {
    throw new RangeError(`the participant's BMI ${bmi} kg/m² is not a BMI: it must lie between ${min} and ${max} kg/m²`);
  }
  return bmi;
}

function checkedPxPerCm(pxPerCm: number | undefined): number | null {
  if (pxPerCm === undefined) return null;
  if (!(Number.isFinite(pxPerCm) && pxPerCm > 0)) throw new RangeError(`the screen calibration ${pxPerCm} px/cm must be a positive number`);
  return pxPerCm;
}

function instructionOf(trial: TrialRecord, protocol: Protocol | undefined): string | null {
  if (!protocol) return null;
  const block = protocol.blocks[trial.blockIndex];
  if (!block) {
    throw new RangeError(`${where(trial)}: the protocol "${protocol.id}" has no block ${trial.blockIndex} (it has ${protocol.blocks.length})`);
  }
  if (block.kind !== trial.blockKind) {
    throw new RangeError(`${where(trial)}: the trial is ${trial.blockKind} but the protocol's block ${trial.blockIndex} is ${block.kind}`);
  }
  return block.kind === 'adjustment' ? block.instruction : block.question;
}

function conditionKey(trial: TrialRecord, protocol: Protocol | undefined): ConditionKey {
  return {
    blockKind: trial.blockKind,
    identity: trial.identity,
    view: trial.view,
    display: trial.blockKind === 'forced-choice' ? trial.display : null,
    instruction: instructionOf(trial, protocol),
  };
}

/** A forced-choice answer as a point of the psychometric function; null when it timed out. */
export function psychometricTrial(trial: ForcedChoiceTrial): PsychometricTrial | null {
  if (trial.outcome === 'timed-out' || trial.choice === null) return null;
  if (trial.display === 'single') {
    if (trial.choice !== 'heavier' && trial.choice !== 'thinner') {
      throw new RangeError(`${where(trial)}: a single display is answered "heavier" or "thinner", not "${trial.choice}"`);
    }
    return { stimulus: trial.stimulusPct, heavier: trial.choice === 'heavier' };
  }
  if (trial.choice !== 'left' && trial.choice !== 'right') {
    throw new RangeError(`${where(trial)}: a pair display is answered "left" or "right", not "${trial.choice}"`);
  }
  if (trial.alteredSide === null) throw new RangeError(`${where(trial)}: a pair display must say on which side the altered body stood`);
  if (trial.stimulusPct === 0) throw new RangeError(`${where(trial)}: a pair display with no change shows the true body twice`);
  const choseAltered = trial.choice === trial.alteredSide;
  const choseThinner = trial.stimulusPct > 0 ? !choseAltered : choseAltered;
  return { stimulus: trial.stimulusPct / 2, heavier: choseThinner };
}

function responseLevels(trials: readonly PsychometricTrial[]): ResponseLevel[] {
  const byLevel = new Map<number, ResponseLevel>();
  for (const { stimulus, heavier } of trials) {
    const level = byLevel.get(stimulus) ?? { stimulusPct: stimulus, n: 0, heavier: 0 };
    level.n += 1;
    if (heavier) level.heavier += 1;
    byLevel.set(stimulus, level);
  }
  return [...byLevel.values()].sort((a, b) => a.stimulusPct - b.stimulusPct);
}

function adjustmentCondition(key: ConditionKey, blocks: number[], trials: AdjustmentTrial[], bmi: number | null): AdjustmentCondition {
  const chosen = trials.filter((t) => t.outcome === 'responded').map((t) => {
    if (!Number.isFinite(t.finalPct)) throw new RangeError(`${where(t)}: finalPct must be a finite number, got ${t.finalPct}`);
    return t.finalPct;
  });
  const chosenPct = meanAndSd(chosen);
  return {
    kind: 'adjustment', key, blocks, answered: chosen.length, timedOut: trials.length - chosen.length,
    chosenPct,
    bpi: meanAndSd(chosen.map(bodyPerceptionIndex)),
    perceivedBmi: bmi === null ? null : meanAndSd(chosen.map((c) => changedBmi(bmi, c))),
    trials,
  };
}

function forcedChoiceCondition(key: ConditionKey, blocks: number[], trials: ForcedChoiceTrial[], options: PsychometricOptions): ForcedChoiceCondition {
  const points = trials.map(psychometricTrial).filter((p): p is PsychometricTrial => p !== null);
  return {
    kind: 'forced-choice', key, blocks, answered: points.length, timedOut: trials.length - points.length,
    stimulusAxis: key.display === 'pair' ? 'midpoint' : 'shown',
    levels: responseLevels(points),
    fit: fitPsychometric(points, options),
  };
}

/** The session's results per condition (see the module's comment for what is computed). */
export function summarizeSession(session: StudySession, options: SummaryOptions = {}): SessionSummary {
  const { protocol } = options;
  if (protocol && protocol.id !== session.protocolId) {
    throw new RangeError(`the protocol "${protocol.id}" is not the one this session ran ("${session.protocolId}")`);
  }
  const bmi = checkedBmi(options.participantBmi ?? session.participantBmi);
  const groups = new Map<string, { key: ConditionKey; trials: TrialRecord[] }>();
  for (const trial of session.trials) {
    const key = conditionKey(trial, protocol);
    const id = JSON.stringify([key.blockKind, key.identity, key.view, key.display, key.instruction]);
    const group = groups.get(id) ?? { key, trials: [] };
    group.trials.push(trial);
    groups.set(id, group);
  }
  const conditions = [...groups.values()].map(({ key, trials }): ConditionSummary => {
    const blocks = [...new Set(trials.map((t) => t.blockIndex))].sort((a, b) => a - b);
    return key.blockKind === 'adjustment'
      ? adjustmentCondition(key, blocks, trials as AdjustmentTrial[], bmi)
      : forcedChoiceCondition(key, blocks, trials as ForcedChoiceTrial[], options.psychometric ?? {});
  });
  return {
    sessionId: session.sessionId,
    participantCode: session.participantCode,
    participantBmi: bmi,
    displayPxPerCm: checkedPxPerCm(options.displayPxPerCm ?? session.displayPxPerCm),
    conditions,
  };
}
