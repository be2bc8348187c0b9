/** The weight dial: the body shown made heavier or thinner by a percentage of its BMI, with the
 * soft tissue alone (the search runs in the model worker, src/model/weightPath.ts). The dial's
 * 0 % is its base body: the body as it was when the dial was first turned after any other edit,
 * or whatever `rebase` made it. On a fitted scan the person follows through the delta edit. */
import type { BodyModelClient } from '../model/bodyModelClient';
import type { BodyStore } from './bodyStore';

/** What the dial needs of the hub. */
export interface WeightDialHost {
  readonly store: BodyStore;
  readonly model: Pick<BodyModelClient, 'weight'>;
}

export interface WeightDialOutcome {
  /** % of the base body's BMI asked. */
  askedPercent: number;
  /** The change the body has, measured on its mesh (volume / stature², % of the base's). */
  reachedPercent: number;
  /** The code now in the store. */
  code: number[];
  /** Stature of the body minus the base body's (mm). */
  statureChangeMm: number;
  /** The BMI changes this base body's path reaches (%). */
  reach: { min: number; max: number };
  /** Worker time of the answer (ms), and of the path's set-up when this answer built it. */
  workerMs: number;
  buildMs: number;
}

export const WEIGHT_DIAL_RANGE = { min: -30, max: 30 } as const;

export class WeightDial {
  readonly range = WEIGHT_DIAL_RANGE;
  private base: { sex: string; code: number[] } | null = null;
  /** The code the dial put in the store last: any other code there means another edit. */
  private lastSet: number[] | null = null;
  private asked = 0;
  private readonly listeners = new Set<(outcome: WeightDialOutcome | null) => void>();

  constructor(private readonly hub: WeightDialHost) {}

  /** The current body becomes 0 %. */
  rebase(): void {
    const { sex, code } = this.hub.store.state;
    this.base = { sex, code: code.slice() };
    this.lastSet = code.slice();
    this.asked = 0;
    this.emit(null);
  }

  /** The last value asked (0 after a rebase or another edit). */
  get percent(): number {
    return this.followsStore() ? this.asked : 0;
  }

  /** The base body's code (null until the dial is first used). */
  get baseCode(): readonly number[] | null {
    return this.followsStore() ? this.base!.code : null;
  }

  /** Hears each outcome shown (null: back at the base after a rebase or another edit). */
  onChange(listener: (outcome: WeightDialOutcome | null) => void): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }

  /** Shows the base body changed by `percent` % of its BMI (clamped to the range); resolves once
   * its code is in the store (the page's decode then shows it). */
  async set(percent: number): Promise<WeightDialOutcome> {
    if (!Number.isFinite(percent)) throw new Error('the weight change must be a number');
    const asked = Math.min(this.range.max, Math.max(this.range.min, percent));
    if (!this.followsStore()) this.rebase();
    const base = this.base!;
    this.asked = asked;
    const answer = await this.hub.model.weight(base.code, asked);
    if (!answer.ok) throw new Error(`the weight dial could not find that body: ${answer.failure}`);
    // The worker's codes are float32: the base body itself stays the code it was (0 %, or a
    // body the model cannot change that way), so the dial never moves it by a rounding.
    const solved = Array.from(answer.solution.code);
    const code = solved.every((value, i) => Math.abs(value - base.code[i]) < 1e-6) ? base.code.slice() : solved;
    const outcome: WeightDialOutcome = { askedPercent: answer.solution.askedPercent, reachedPercent: answer.solution.reachedPercent, code,
      statureChangeMm: answer.solution.statureChangeMm, reach: answer.reach, workerMs: answer.ms, buildMs: answer.buildMs };
    // A newer base (another edit, another model) meanwhile makes this answer stale.
    if (this.base !== base || this.hub.store.state.sex !== base.sex) return outcome;
    this.lastSet = code;
    this.hub.store.setCode(code, 'weight-dial');
    this.emit(outcome);
    return outcome;
  }

  /** Whether the store still holds the dial's body (else the next turn starts from what it holds). */
  private followsStore(): boolean {
    const { sex, code } = this.hub.store.state;
    return this.base !== null && this.lastSet !== null && this.base.sex === sex && sameCode(this.lastSet, code);
  }

  private emit(outcome: WeightDialOutcome | null): void {
    for (const listener of this.listeners) listener(outcome);
  }
}

function sameCode(a: readonly number[], b: readonly number[]): boolean {
  return a.length === b.length && a.every((value, i) => value === b[i]);
}
