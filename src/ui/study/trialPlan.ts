/** The order of a study session's trials, worked out from its protocol: per block, the start
 * offsets of an adjustment (seeded, on the sides the protocol allows), the stimuli of a forced
 * choice from the constant-stimuli list or a staircase driven by the answers, the side the
 * altered body stands on in a pair, and where a break falls. Pure: the page asks it what comes
 * next and tells it what was answered. */
import { seededUniform } from '../../model/latentSpace';
import { PCT_LIMIT, plannedTrials, type AdjustmentBlock, type Block, type ForcedChoiceBlock, type PctRange, type Protocol, type StartOffsetRange } from '../../study/protocol';
import { Staircase, constantStimulusTrials } from '../../study/staircase';
import type { Side } from '../../study/trialLog';

/** A staircase trial the participant let time run out on is shown again; this many tries in all
 * end the block, so a participant who no longer answers does not keep the session going. */
export const MAX_STAIRCASE_PRESENTATIONS = 500;

export interface PlannedAdjustment {
  kind: 'adjustment';
  blockIndex: number;
  trialIndex: number;
  block: AdjustmentBlock;
  /** Where the dial starts, in % BMI from the body of the condition. */
  startOffsetPct: number;
}

export interface PlannedForcedChoice {
  kind: 'forced-choice';
  blockIndex: number;
  trialIndex: number;
  block: ForcedChoiceBlock;
  stimulusPct: number;
  /** Pair display: where the altered body stands; null for a single body. */
  alteredSide: Side | null;
}

export type PlannedTrial = PlannedAdjustment | PlannedForcedChoice;

/** What a trial's answer tells the plan (a forced choice's feeds its staircase). */
export type TrialAnswer =
  | { kind: 'adjustment' }
  | { kind: 'forced-choice'; choice: 'heavier' | 'thinner' | 'left' | 'right' | null };

/** A seed for one block, from the session's and the block's place, so every block draws its own
 * numbers and a session can be replayed from its seed. */
export function blockSeed(sessionSeed: number, blockIndex: number, salt = 0): number {
  let h = (sessionSeed ^ 0x9e3779b9) >>> 0;
  h = Math.imul(h ^ (blockIndex + 1), 0x85ebca6b) >>> 0;
  h = Math.imul(h ^ (salt + 0x27d4eb2f), 0xc2b2ae35) >>> 0;
  return (h ^ (h >>> 16)) >>> 0;
}

/** Start offsets of an adjustment block: a size drawn uniformly from [min, max], heavier or
 * thinner as `sides` says (both: either, with equal chance). */
export function startOffsets(range: StartOffsetRange, count: number, seed: number): number[] {
  const uniform = seededUniform(seed);
  const out: number[] = [];
  for (let i = 0; i < count; i++) {
    const size = range.min + (range.max - range.min) * uniform();
    const sign = range.sides === 'above' ? 1 : range.sides === 'below' ? -1 : uniform() < 0.5 ? -1 : 1;
    out.push(sign * size);
  }
  return out;
}

/** The altered body's side for each trial of a pair block: balanced halves, shuffled. */
export function alteredSides(count: number, seed: number): Side[] {
  const uniform = seededUniform(seed);
  const sides: Side[] = Array.from({ length: count }, (_, i) => (i % 2 === 0 ? 'left' : 'right'));
  for (let i = sides.length - 1; i > 0; i--) {
    const j = Math.floor(uniform() * (i + 1));
    [sides[i], sides[j]] = [sides[j], sides[i]];
  }
  return sides;
}

/** Whether an answer counts as "heavier" for the staircase, the same way the session summary
 * reads it (src/study/summary.ts): in a single display her word; in a pair, that she took the
 * thinner of the two bodies for herself, so the other one looked heavier than her. Either way
 * the share of "heavier" answers rises with the change shown. */
export function answeredHeavier(trial: PlannedForcedChoice, choice: 'heavier' | 'thinner' | 'left' | 'right'): boolean {
  if (trial.block.display === 'single') return choice === 'heavier';
  const choseAltered = choice === trial.alteredSide;
  return trial.stimulusPct > 0 ? !choseAltered : choseAltered;
}

interface BlockCursor {
  readonly done: boolean;
  current(): PlannedTrial;
  answer(answer: TrialAnswer): void;
}

class ListCursor implements BlockCursor {
  private index = 0;
  constructor(private readonly trials: PlannedTrial[]) {}
  get done(): boolean {
    return this.index >= this.trials.length;
  }
  current(): PlannedTrial {
    return this.trials[this.index];
  }
  answer(): void {
    this.index++;
  }
}

class StaircaseCursor implements BlockCursor {
  private presented = 0;
  private trialIndex = 0;
  private readonly staircase: Staircase;
  private readonly uniform: () => number;
  private side: Side | null;

  constructor(private readonly block: ForcedChoiceBlock, private readonly blockIndex: number, seed: number) {
    if (block.stimuli.method !== 'staircase') throw new Error('a staircase cursor needs staircase stimuli');
    const { startPct, rule, stepsPct, boundsPct, stop } = block.stimuli;
    this.staircase = new Staircase({
      start: startPct, down: rule.down, steps: stepsPct, min: boundsPct.min, max: boundsPct.max,
      ...('reversals' in stop ? { maxReversals: stop.reversals } : { maxTrials: stop.trials }),
    });
    this.uniform = seededUniform(seed);
    this.side = this.drawSide();
  }

  get done(): boolean {
    return this.staircase.done || this.presented >= MAX_STAIRCASE_PRESENTATIONS;
  }

  current(): PlannedTrial {
    let stimulusPct = this.staircase.next();
    // Two true bodies side by side cannot be told apart (and no answer to them can be read): a
    // pair whose track stands at 0 shows the smallest step heavier, and logs that.
    if (this.block.display === 'pair' && stimulusPct === 0) stimulusPct = this.smallestStep;
    return { kind: 'forced-choice', blockIndex: this.blockIndex, trialIndex: this.trialIndex, block: this.block,
      stimulusPct, alteredSide: this.side };
  }

  answer(answer: TrialAnswer): void {
    if (answer.kind !== 'forced-choice') throw new Error('a forced-choice block takes forced-choice answers');
    const trial = this.current() as PlannedForcedChoice;
    this.presented++;
    this.trialIndex++;
    if (answer.choice !== null) this.staircase.respond(answeredHeavier(trial, answer.choice));
    this.side = this.drawSide();
  }

  private get smallestStep(): number {
    const { stimuli } = this.block;
    return stimuli.method === 'staircase' ? stimuli.stepsPct[stimuli.stepsPct.length - 1] : 1;
  }

  private drawSide(): Side | null {
    return this.block.display === 'pair' ? (this.uniform() < 0.5 ? 'left' : 'right') : null;
  }
}

function blockCursor(block: Block, blockIndex: number, sessionSeed: number, limits: PctRange): BlockCursor {
  if (block.kind === 'adjustment') {
    // A start the page cannot show is held at the edge it can, and logged as shown.
    const low = Math.max(block.dialRangePct.min, limits.min);
    const high = Math.min(block.dialRangePct.max, limits.max);
    const offsets = startOffsets(block.startOffsetPct, block.repetitions, blockSeed(sessionSeed, blockIndex))
      .map((x) => Math.min(high, Math.max(low, x)));
    return new ListCursor(offsets.map((startOffsetPct, trialIndex) =>
      ({ kind: 'adjustment', blockIndex, trialIndex, block, startOffsetPct })));
  }
  if (block.stimuli.method === 'staircase') return new StaircaseCursor(block, blockIndex, blockSeed(sessionSeed, blockIndex));
  const { levelsPct, repetitions, seed } = block.stimuli;
  // The stimuli's order is the protocol's own seed (the same for every participant, as the
  // protocol says); the sides of a pair are the session's.
  const stimuli = constantStimulusTrials(levelsPct, repetitions, seed);
  const sides = block.display === 'pair' ? alteredSides(stimuli.length, blockSeed(sessionSeed, blockIndex, 1)) : null;
  return new ListCursor(stimuli.map((stimulusPct, trialIndex) => ({
    kind: 'forced-choice', blockIndex, trialIndex, block, stimulusPct, alteredSide: sides ? sides[trialIndex] : null,
  })));
}

/** Walks a protocol's blocks in order. `current` is the trial to run (null once the session is
 * over); `answer` records its outcome and moves on; `breakDue` says whether a rest screen comes
 * before the next trial. */
export class TrialPlan {
  private blockIndex = 0;
  private cursor: BlockCursor | null;
  private doneInBlock = 0;
  private pendingBreak = false;

  /** `limits`: the body changes the page can show (the weight dial's range). */
  constructor(readonly protocol: Protocol, readonly sessionSeed: number, private readonly limits: PctRange = { min: -PCT_LIMIT, max: PCT_LIMIT }) {
    this.cursor = null;
    this.enterBlock(0);
  }

  get current(): PlannedTrial | null {
    return this.cursor && !this.cursor.done ? this.cursor.current() : null;
  }

  get finished(): boolean {
    return this.current === null;
  }

  /** A break is due before the trial now current (the block's breakAfterTrials was reached,
   * and the block goes on). */
  get breakDue(): boolean {
    return this.pendingBreak && !this.finished;
  }

  /** The break was taken. */
  breakTaken(): void {
    this.pendingBreak = false;
  }

  /** The share of the session's trials done, 0 to 1, for a progress bar; blocks whose length
   * is not known in advance (a staircase stopping on reversals) count as one share each. */
  get progress(): number {
    const blocks = this.protocol.blocks.length;
    if (this.finished) return 1;
    const planned = this.plannedInBlock();
    const within = planned === null ? 0.5 : Math.min(1, this.doneInBlock / planned);
    return (this.blockIndex + within) / blocks;
  }

  answer(answer: TrialAnswer): void {
    const trial = this.current;
    if (!trial || !this.cursor) throw new Error('the session has no trial left to answer');
    if (answer.kind !== trial.kind) throw new Error(`trial ${trial.trialIndex} of block ${trial.blockIndex} is ${trial.kind}, not ${answer.kind}`);
    this.cursor.answer(answer);
    this.doneInBlock++;
    const every = trial.block.breakAfterTrials;
    this.pendingBreak = every !== undefined && this.doneInBlock % every === 0 && !this.cursor.done;
    if (this.cursor.done) this.enterBlock(this.blockIndex + 1);
  }

  private plannedInBlock(): number | null {
    return plannedTrials(this.protocol.blocks[this.blockIndex]);
  }

  private enterBlock(index: number): void {
    this.doneInBlock = 0;
    this.blockIndex = index;
    const block = this.protocol.blocks[index];
    this.cursor = block ? blockCursor(block, index, this.sessionSeed, this.limits) : null;
  }
}
