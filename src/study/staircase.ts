/** Trial sequences for the "thinner or heavier than you?" task: an adaptive transformed
 * up-down staircase, and the shuffled list of the method of constant stimuli. Stimuli are BMI
 * changes in percent. */
import { seededUniform } from '../model/latentSpace';

export interface StaircaseOptions {
  /** The first stimulus, in % BMI. */
  start: number;
  /** k of the k-down-1-up rule: k "heavier" answers in a row step down, one "thinner" steps
   * up, so the track settles where P("heavier") = 0.5^(1/k): 50 %, 70.7 % or 79.4 %. */
  down: 1 | 2 | 3;
  /** Step sizes in % BMI; the next one is taken after each reversal, the last one is kept:
   * big steps find the region fast, small ones then measure it. */
  steps: readonly number[];
  /** The stimulus range the body model can show. */
  min: number;
  max: number;
  /** Stop after this many reversals; at least one of the stop rules must be given. */
  maxReversals?: number;
  /** Stop after this many trials. */
  maxTrials?: number;
}

export interface StaircaseTrial {
  stimulus: number;
  heavier: boolean;
  /** Whether this answer turned the track around. */
  reversal: boolean;
}

/** P("heavier") a k-down-1-up track converges to. */
export function staircaseTarget(down: 1 | 2 | 3): number {
  return Math.pow(0.5, 1 / down);
}

/** A k-down-1-up staircase as a small state machine: next() is the stimulus to show,
 * respond() takes her answer. */
export class Staircase {
  readonly target: number;
  private readonly options: StaircaseOptions;
  private stimulus: number;
  private run = 0;
  private direction: -1 | 0 | 1 = 0;
  private readonly trials: StaircaseTrial[] = [];
  private readonly reversalStimuli: number[] = [];

  constructor(options: StaircaseOptions) {
    const { start, down, steps, min, max, maxReversals, maxTrials } = options;
    if (![1, 2, 3].includes(down)) throw new RangeError(`down ${down}: the rule is 1-, 2- or 3-down-1-up`);
    if (!(min < max)) throw new RangeError(`stimulus range [${min}, ${max}] is empty`);
    if (!(start >= min && start <= max)) throw new RangeError(`start ${start} lies outside [${min}, ${max}]`);
    if (steps.length === 0 || steps.some((s) => !(s > 0))) throw new RangeError('steps must be positive sizes, at least one');
    if (maxReversals === undefined && maxTrials === undefined) throw new RangeError('a staircase needs maxReversals or maxTrials to stop');
    if (maxReversals !== undefined && !(maxReversals >= 1)) throw new RangeError(`maxReversals ${maxReversals} must be at least 1`);
    if (maxTrials !== undefined && !(maxTrials >= 1)) throw new RangeError(`maxTrials ${maxTrials} must be at least 1`);
    this.options = { ...options, steps: [...steps] };
    this.target = staircaseTarget(down);
    this.stimulus = start;
  }

  get done(): boolean {
    const { maxReversals, maxTrials } = this.options;
    return (maxReversals !== undefined && this.reversalStimuli.length >= maxReversals)
      || (maxTrials !== undefined && this.trials.length >= maxTrials);
  }

  get reversals(): number {
    return this.reversalStimuli.length;
  }

  /** The stimuli at which the track turned, in order. */
  get reversalPoints(): readonly number[] {
    return this.reversalStimuli;
  }

  get history(): readonly StaircaseTrial[] {
    return this.trials;
  }

  /** The step the next move will take: one size further down the list per reversal. */
  get step(): number {
    const { steps } = this.options;
    return steps[Math.min(this.reversalStimuli.length, steps.length - 1)];
  }

  next(): number {
    if (this.done) throw new Error('the staircase has stopped');
    return this.stimulus;
  }

  respond(heavier: boolean): void {
    if (this.done) throw new Error('the staircase has stopped');
    const shown = this.stimulus;
    let move: -1 | 0 | 1 = 0;
    if (heavier) {
      this.run += 1;
      if (this.run >= this.options.down) move = -1;
    } else {
      move = 1;
    }
    if (move !== 0) this.run = 0;
    const reversal = move !== 0 && this.direction !== 0 && move !== this.direction;
    if (reversal) this.reversalStimuli.push(shown);
    // The step is read after the reversal is counted: the turn itself is made with the smaller step.
    if (move !== 0) {
      this.direction = move;
      this.stimulus = Math.min(this.options.max, Math.max(this.options.min, shown + move * this.step));
    }
    this.trials.push({ stimulus: shown, heavier, reversal });
  }

  /** The usual threshold estimate: the mean stimulus of the last reversals, the first
   * `discard` ones left out because they still carry the start and the big steps. */
  estimate(discard = 2): number | null {
    const kept = this.reversalStimuli.slice(discard);
    if (kept.length === 0) return null;
    return kept.reduce((sum, x) => sum + x, 0) / kept.length;
  }
}

/** The method of constant stimuli: every level `repetitions` times, in a seeded random order so
 * a session can be replayed exactly and no level follows a pattern she could learn. */
export function constantStimulusTrials(levels: readonly number[], repetitions: number, seed: number): number[] {
  if (levels.length === 0) throw new RangeError('constant stimuli need at least one level');
  if (levels.some((l) => !Number.isFinite(l))) throw new RangeError('every level must be a finite % BMI change');
  if (!Number.isInteger(repetitions) || repetitions < 1) throw new RangeError(`repetitions ${repetitions} must be a whole number ≥ 1`);
  const trials: number[] = [];
  for (let r = 0; r < repetitions; r++) trials.push(...levels);
  return shuffle(trials, seed);
}

/** Fisher–Yates with a seeded generator: a uniform permutation, reproducible. */
export function shuffle<T>(items: readonly T[], seed: number): T[] {
  const uniform = seededUniform(seed);
  const out = items.slice();
  for (let i = out.length - 1; i > 0; i--) {
    const j = Math.floor(uniform() * (i + 1));
    [out[i], out[j]] = [out[j], out[i]];
  }
  return out;
}
