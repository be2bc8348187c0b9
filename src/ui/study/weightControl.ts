/** The weight dial as the study mode uses it (the hub's `weight`, a WeightDial): body changes in
 * percent of the base body's BMI, soft tissue only. Written as an interface so the study mode
 * depends on what it asks of the dial, not on how the dial reaches its code. */
export interface WeightOutcome {
  /** % of the base body's BMI asked. */
  askedPercent: number;
  /** The change the body has, measured on its mesh (volume / stature²). */
  reachedPercent: number;
  /** The code now in the store. */
  code: number[];
}

export interface WeightControl {
  /** The current body becomes 0 %. */
  rebase(): void;
  /** The base body changed by `percent` % of its BMI; resolves once the code is in the store. */
  set(percent: number): Promise<WeightOutcome>;
  readonly percent: number;
  readonly range: { min: number; max: number };
}
