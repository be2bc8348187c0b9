/** A simulated observer with a known PSE, JND and lapse rate, and the recovery check built on
 * it: whether the fit gives back what the observer was made with, over many short sessions. */
import { seededUniform } from '../model/latentSpace';
import { fitPsychometric, jndPerSigma, probabilityHeavier, type PsychometricParameters, type PsychometricShape, type PsychometricTrial } from './psychometric';
import { constantStimulusTrials, shuffle } from './staircase';

export interface ObserverTraits {
  /** The BMI change (%) she takes for her own body. */
  pse: number;
  /** x₇₅ − x₅₀ of her lapse-free function, in % BMI (the fit's JND definition). */
  jnd: number;
  /** The share of trials she answers at random. */
  lapse: number;
  shape?: PsychometricShape;
  seed: number;
}

/** Answers "heavier than you?" by the psychometric function, from a seeded generator: the
 * same seed gives the same answers to the same stimuli. */
export class SimulatedObserver {
  readonly shape: PsychometricShape;
  readonly parameters: PsychometricParameters;
  private readonly uniform: () => number;

  constructor(traits: ObserverTraits) {
    if (!(traits.jnd > 0)) throw new RangeError(`jnd ${traits.jnd} must be positive`);
    if (!(traits.lapse >= 0 && traits.lapse < 1)) throw new RangeError(`lapse ${traits.lapse} must lie in [0, 1)`);
    this.shape = traits.shape ?? 'gaussian';
    this.parameters = { pse: traits.pse, sigma: traits.jnd / jndPerSigma(this.shape), lapse: traits.lapse };
    this.uniform = seededUniform(traits.seed);
  }

  probabilityHeavier(stimulus: number): number {
    return probabilityHeavier(this.shape, this.parameters, stimulus);
  }

  respond(stimulus: number): boolean {
    return this.uniform() < this.probabilityHeavier(stimulus);
  }
}

export interface RecoveryOptions {
  sessions: number;
  trials: number;
  seed: number;
  /** The constant-stimulus levels, % BMI; by default −22.5 … +22.5 in 5 % steps. */
  levels?: readonly number[];
  /** Bootstrap resamples per session; 0 (the default) skips the intervals and their coverage. */
  resamples?: number;
  /** The fit's lapse bound (see PsychometricOptions.maxLapse). */
  maxLapse?: number;
  /** The simulated observers' JND range, % BMI. */
  jndRange?: readonly [number, number];
}

export interface RecoveryFigures {
  /** Mean |PSE − true PSE| over the fitted sessions, in % BMI. */
  pseErrorPct: number;
  /** Mean |JND − true JND| / true JND over the fitted sessions. */
  jndErrorRel: number;
  /** Shares of sessions whose interval holds the true value; null without resamples. */
  pseCoverage: number | null;
  jndCoverage: number | null;
  /** Sessions whose data could not be fitted (left out of the means). */
  failures: number;
  sessions: number;
}

export const DEFAULT_RECOVERY_LEVELS: readonly number[] = Array.from({ length: 10 }, (_, i) => -22.5 + 5 * i);

/** `count` trials over the levels, as balanced as the count allows, in seeded random order. */
function balancedTrials(levels: readonly number[], count: number, seed: number): number[] {
  const repetitions = Math.floor(count / levels.length);
  const full = repetitions > 0 ? constantStimulusTrials(levels, repetitions, seed) : [];
  const extra = shuffle(levels, seed + 1).slice(0, count - full.length);
  return shuffle([...full, ...extra], seed + 2);
}

/** Fits `sessions` simulated constant-stimulus sessions of `trials` trials each and reports how
 * far the estimates fall from the truth. Each session draws its own observer (PSE −5 … +5 %,
 * JND 4 … 7 %, lapse 0 … 4 %), so the figures are not tuned to one point of the range. */
export function simulatedRecovery(options: RecoveryOptions): RecoveryFigures {
  const { sessions, trials, seed } = options;
  const levels = options.levels ?? DEFAULT_RECOVERY_LEVELS;
  const resamples = options.resamples ?? 0;
  if (!Number.isInteger(sessions) || sessions < 1) throw new RangeError(`sessions ${sessions} must be a whole number ≥ 1`);
  if (!Number.isInteger(trials) || trials < 1) throw new RangeError(`trials ${trials} must be a whole number ≥ 1`);
  const [jndLow, jndHigh] = options.jndRange ?? [4, 7];
  const draw = seededUniform(seed);
  let pseError = 0;
  let jndError = 0;
  let pseCovered = 0;
  let jndCovered = 0;
  let fitted = 0;
  for (let s = 0; s < sessions; s++) {
    const truth = { pse: -5 + 10 * draw(), jnd: jndLow + (jndHigh - jndLow) * draw(), lapse: 0.04 * draw() };
    const sessionSeed = Math.floor(draw() * 2 ** 31);
    const observer = new SimulatedObserver({ ...truth, seed: sessionSeed });
    const answers: PsychometricTrial[] = balancedTrials(levels, trials, sessionSeed + 1)
      .map((stimulus) => ({ stimulus, heavier: observer.respond(stimulus) }));
    const fit = fitPsychometric(answers, { resamples, seed: sessionSeed + 2, maxLapse: options.maxLapse });
    if (!fit.ok) continue;
    fitted += 1;
    pseError += Math.abs(fit.pse - truth.pse);
    jndError += Math.abs(fit.jnd - truth.jnd) / truth.jnd;
    if (fit.ci) {
      if (fit.ci.pse[0] <= truth.pse && truth.pse <= fit.ci.pse[1]) pseCovered += 1;
      if (fit.ci.jnd[0] <= truth.jnd && truth.jnd <= fit.ci.jnd[1]) jndCovered += 1;
    }
  }
  const share = (count: number): number => (fitted > 0 ? count / fitted : NaN);
  return {
    pseErrorPct: share(pseError),
    jndErrorRel: share(jndError),
    pseCoverage: resamples > 0 ? share(pseCovered) : null,
    jndCoverage: resamples > 0 ? share(jndCovered) : null,
    failures: sessions - fitted,
    sessions,
  };
}
