/** The psychometric function of a body-size judgement: P("heavier than you") against the shown
 * body's BMI change in percent, fitted by maximum likelihood to forced-choice trials.
 *
 *   P(x) = λ/2 + (1 − λ) F((x − μ) / σ)
 *
 * Guess rate is zero (the observer compares, never guesses a fixed answer) and lapses are
 * symmetric: a lapsing trial says "heavier" or "thinner" with equal chance, so P runs from λ/2
 * to 1 − λ/2. PSE = μ, the change the patient takes for her own body. JND = x₇₅ − x₅₀ of F
 * (lapses left out), so it measures the observer's precision and not her attention: 0.6745 σ
 * for the cumulative Gaussian, ln 3 · σ for the logistic. */
import { seededUniform } from '../model/latentSpace';

export type PsychometricShape = 'gaussian' | 'logistic';

/** One forced-choice answer: the shown body's BMI change (%) and whether she said "heavier". */
export interface PsychometricTrial {
  stimulus: number;
  heavier: boolean;
}

export interface PsychometricParameters {
  /** The 50 % point of F, in % BMI: the point of subjective equality. */
  pse: number;
  /** The scale of F, in % BMI. */
  sigma: number;
  /** The lapse rate λ: the share of trials answered at random. */
  lapse: number;
}

export const JND_DEFINITION = 'x75 − x50 of F (the lapse-free function): 0.6745 σ (Gaussian), ln 3 · σ (logistic)';

/** erfc with fractional error below 1.2e-7 over the whole line (Chebyshev fit, Numerical
 * Recipes' erfcc): tail probabilities keep their relative precision, which the likelihood of a
 * surprising answer needs. */
function erfc(x: number): number {
  const z = Math.abs(x);
  const t = 1 / (1 + 0.5 * z);
  const poly = -z * z - 1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 + t * (-0.18628806
    + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277))))))));
  const value = t * Math.exp(poly);
  return x >= 0 ? value : 2 - value;
}

/** The lapse-free sigmoid F at a standardized stimulus z. */
export function sigmoid(shape: PsychometricShape, z: number): number {
  return shape === 'gaussian' ? 0.5 * erfc(-z / Math.SQRT2) : 1 / (1 + Math.exp(-z));
}

/** F⁻¹(p) by bisection: only a handful of calls (targets, definitions), so simplicity wins. */
export function sigmoidQuantile(shape: PsychometricShape, p: number): number {
  if (!(p > 0 && p < 1)) throw new RangeError(`quantile of ${p}: p must lie in (0, 1)`);
  if (shape === 'logistic') return Math.log(p / (1 - p));
  let low = -40;
  let high = 40;
  for (let i = 0; i < 200 && high - low > 1e-13; i++) {
    const mid = 0.5 * (low + high);
    if (sigmoid(shape, mid) < p) low = mid;
    else high = mid;
  }
  return 0.5 * (low + high);
}

/** JND / σ for a shape, by the definition above. */
export function jndPerSigma(shape: PsychometricShape): number {
  return sigmoidQuantile(shape, 0.75);
}

/** P("heavier") at stimulus x. */
export function probabilityHeavier(shape: PsychometricShape, parameters: PsychometricParameters, x: number): number {
  const { pse, sigma, lapse } = parameters;
  return lapse / 2 + (1 - lapse) * sigmoid(shape, (x - pse) / sigma);
}

export type PsychometricFailureReason =
  | 'invalid-trial'
  | 'too-few-trials'
  | 'single-stimulus-level'
  | 'all-same-response';

/** Data from which no function can be fitted: the reason, and what it means in words. */
export interface PsychometricFailure {
  ok: false;
  reason: PsychometricFailureReason;
  detail: string;
  trials: number;
}

export interface PsychometricFit extends PsychometricParameters {
  ok: true;
  shape: PsychometricShape;
  /** x₇₅ − x₅₀ of F, in % BMI (see jndDefinition). */
  jnd: number;
  jndDefinition: string;
  logLikelihood: number;
  /** Bias-corrected percentile intervals of a seeded parametric bootstrap; null when no
   * resamples were asked. */
  ci: { pse: [number, number]; jnd: [number, number]; level: number; resamples: number } | null;
  /** Whether the optimizer met its tolerance rather than its iteration limit. */
  converged: boolean;
  trials: number;
  levels: number;
}

export type PsychometricResult = PsychometricFit | PsychometricFailure;

export interface PsychometricOptions {
  shape?: PsychometricShape;
  /** Upper bound of λ: lapses beyond it are a broken session, not an observer. */
  maxLapse?: number;
  /** Fewer trials than this are refused: a 3-parameter fit on less data is noise. */
  minTrials?: number;
  /** Parametric bootstrap resamples for the intervals; 0 leaves ci null. */
  resamples?: number;
  /** Coverage of the intervals. */
  level?: number;
  seed?: number;
}

/** Trials grouped by stimulus level: the likelihood then costs one term per level. */
interface Levels {
  stimulus: Float64Array;
  count: Float64Array;
  heavier: Float64Array;
}

function groupByLevel(trials: readonly PsychometricTrial[]): Levels {
  const byStimulus = new Map<number, { count: number; heavier: number }>();
  for (const { stimulus, heavier } of trials) {
    const level = byStimulus.get(stimulus) ?? { count: 0, heavier: 0 };
    level.count += 1;
    if (heavier) level.heavier += 1;
    byStimulus.set(stimulus, level);
  }
  const stimuli = [...byStimulus.keys()].sort((a, b) => a - b);
  return {
    stimulus: Float64Array.from(stimuli),
    count: Float64Array.from(stimuli, (s) => byStimulus.get(s)!.count),
    heavier: Float64Array.from(stimuli, (s) => byStimulus.get(s)!.heavier),
  };
}

const PROBABILITY_FLOOR = 1e-15;

function logLikelihood(shape: PsychometricShape, parameters: PsychometricParameters, levels: Levels, heavier: Float64Array): number {
  let sum = 0;
  for (let i = 0; i < levels.stimulus.length; i++) {
    const p = Math.min(1 - PROBABILITY_FLOOR, Math.max(PROBABILITY_FLOOR, probabilityHeavier(shape, parameters, levels.stimulus[i])));
    sum += heavier[i] * Math.log(p) + (levels.count[i] - heavier[i]) * Math.log(1 - p);
  }
  return sum;
}

/** The search runs over unbounded (μ, log σ, logit(λ / λmax)); the box keeps separated data
 * (a step function) from sending σ to zero or μ to infinity. */
interface SearchBox {
  muLow: number;
  muHigh: number;
  logSigmaLow: number;
  logSigmaHigh: number;
  maxLapse: number;
}

const LOGIT_LIMIT = 15;

function toParameters(point: readonly number[], box: SearchBox): PsychometricParameters {
  const clamp = (v: number, lo: number, hi: number): number => Math.min(hi, Math.max(lo, v));
  const logit = clamp(point[2], -LOGIT_LIMIT, LOGIT_LIMIT);
  return {
    pse: clamp(point[0], box.muLow, box.muHigh),
    sigma: Math.exp(clamp(point[1], box.logSigmaLow, box.logSigmaHigh)),
    lapse: box.maxLapse / (1 + Math.exp(-logit)),
  };
}

function toPoint(parameters: PsychometricParameters, box: SearchBox): number[] {
  const share = Math.min(1 - 1e-6, Math.max(1e-6, parameters.lapse / box.maxLapse));
  return [parameters.pse, Math.log(parameters.sigma), Math.log(share / (1 - share))];
}

interface Minimum {
  point: number[];
  value: number;
  converged: boolean;
}

/** Nelder–Mead with the standard coefficients: derivative-free, deterministic, and at home on
 * the flat ridges the lapse parameter makes. */
function nelderMead(objective: (point: readonly number[]) => number, start: readonly number[], scale: readonly number[], maxIterations: number): Minimum {
  const n = start.length;
  const simplex: number[][] = [start.slice()];
  for (let i = 0; i < n; i++) {
    const vertex = start.slice();
    vertex[i] += scale[i];
    simplex.push(vertex);
  }
  const values = simplex.map(objective);
  const order = (): void => {
    const indices = values.map((_, i) => i).sort((a, b) => values[a] - values[b]);
    const sortedSimplex = indices.map((i) => simplex[i]);
    const sortedValues = indices.map((i) => values[i]);
    simplex.splice(0, simplex.length, ...sortedSimplex);
    values.splice(0, values.length, ...sortedValues);
  };
  const along = (from: readonly number[], to: readonly number[], t: number): number[] => from.map((v, i) => v + t * (to[i] - v));
  for (let iteration = 0; iteration < maxIterations; iteration++) {
    order();
    const spread = values[n] - values[0];
    let size = 0;
    for (let v = 1; v <= n; v++) for (let i = 0; i < n; i++) size = Math.max(size, Math.abs(simplex[v][i] - simplex[0][i]));
    if (spread < 1e-10 && size < 1e-7) return { point: simplex[0], value: values[0], converged: true };
    const centroid = new Array<number>(n).fill(0);
    for (let v = 0; v < n; v++) for (let i = 0; i < n; i++) centroid[i] += simplex[v][i] / n;
    const worst = simplex[n];
    const reflected = along(centroid, worst, -1);
    const reflectedValue = objective(reflected);
    if (reflectedValue < values[0]) {
      const expanded = along(centroid, worst, -2);
      const expandedValue = objective(expanded);
      if (expandedValue < reflectedValue) [simplex[n], values[n]] = [expanded, expandedValue];
      else [simplex[n], values[n]] = [reflected, reflectedValue];
    } else if (reflectedValue < values[n - 1]) {
      [simplex[n], values[n]] = [reflected, reflectedValue];
    } else {
      const outside = reflectedValue < values[n];
      const contracted = along(centroid, worst, outside ? -0.5 : 0.5);
      const contractedValue = objective(contracted);
      if (contractedValue < (outside ? reflectedValue : values[n])) {
        [simplex[n], values[n]] = [contracted, contractedValue];
      } else {
        for (let v = 1; v <= n; v++) {
          simplex[v] = along(simplex[0], simplex[v], 0.5);
          values[v] = objective(simplex[v]);
        }
      }
    }
  }
  order();
  return { point: simplex[0], value: values[0], converged: false };
}

function searchBox(levels: Levels, maxLapse: number): SearchBox {
  const low = levels.stimulus[0];
  const high = levels.stimulus[levels.stimulus.length - 1];
  const range = high - low;
  return {
    muLow: low - range,
    muHigh: high + range,
    logSigmaLow: Math.log(range / 1000),
    logSigmaHigh: Math.log(range * 10),
    maxLapse,
  };
}

/** The best point of a coarse grid: Nelder–Mead then starts in the right basin, whatever the
 * data, and the fit stays deterministic. */
function gridStart(shape: PsychometricShape, levels: Levels, box: SearchBox): PsychometricParameters {
  const low = levels.stimulus[0];
  const high = levels.stimulus[levels.stimulus.length - 1];
  const range = high - low;
  let best: PsychometricParameters = { pse: 0.5 * (low + high), sigma: range / 4, lapse: box.maxLapse / 10 };
  let bestValue = -Infinity;
  for (let m = 0; m <= 16; m++) {
    for (let s = 0; s <= 10; s++) {
      for (const lapseShare of [0.02, 0.5]) {
        const candidate = { pse: low + (range * m) / 16, sigma: (range / 50) * Math.pow(50, s / 10), lapse: box.maxLapse * lapseShare };
        const value = logLikelihood(shape, candidate, levels, levels.heavier);
        if (value > bestValue) [best, bestValue] = [candidate, value];
      }
    }
  }
  return best;
}

interface MaximumLikelihood {
  parameters: PsychometricParameters;
  logLikelihood: number;
  converged: boolean;
}

/** Nelder–Mead, restarted once from its own result for the reported fit: a collapsed simplex
 * on a ridge is the one way it stops short, and a fresh simplex undoes it. A bootstrap refit
 * starts next to its answer and takes one run. */
function maximizeLikelihood(shape: PsychometricShape, levels: Levels, heavier: Float64Array, box: SearchBox, start: PsychometricParameters, restart: boolean): MaximumLikelihood {
  const objective = (point: readonly number[]): number => -logLikelihood(shape, toParameters(point, box), levels, heavier);
  const scale = [Math.max(1, start.sigma), 0.5, 1];
  let minimum = nelderMead(objective, toPoint(start, box), restart ? scale : scale.map((s) => s / 4), 600);
  if (restart) minimum = nelderMead(objective, minimum.point, scale.map((s) => s / 4), 600);
  return { parameters: toParameters(minimum.point, box), logLikelihood: -minimum.value, converged: minimum.converged };
}

function checkTrials(trials: readonly PsychometricTrial[], minTrials: number): PsychometricFailure | null {
  const fail = (reason: PsychometricFailureReason, detail: string): PsychometricFailure => ({ ok: false, reason, detail, trials: trials.length });
  const invalid = trials.findIndex((t) => !Number.isFinite(t.stimulus) || typeof t.heavier !== 'boolean');
  if (invalid >= 0) return fail('invalid-trial', `trial ${invalid} has no finite stimulus or no yes/no answer`);
  if (trials.length < minTrials) return fail('too-few-trials', `${trials.length} trials; a fit needs at least ${minTrials}`);
  if (new Set(trials.map((t) => t.stimulus)).size < 2) return fail('single-stimulus-level', 'every trial showed the same stimulus: no slope can be seen');
  const heavier = trials.filter((t) => t.heavier).length;
  if (heavier === 0 || heavier === trials.length) {
    return fail('all-same-response', `every answer was "${heavier === 0 ? 'thinner' : 'heavier'}": the PSE lies outside the tested range`);
  }
  return null;
}

/** The value below which a share q of the sorted values lies, interpolated linearly. */
function percentile(sorted: readonly number[], q: number): number {
  const position = q * (sorted.length - 1);
  const below = Math.floor(position);
  const above = Math.min(sorted.length - 1, below + 1);
  return sorted[below] + (position - below) * (sorted[above] - sorted[below]);
}

/** Maximum-likelihood fit of the psychometric function to per-trial answers, with
 * bias-corrected percentile intervals for PSE and JND from a parametric bootstrap (answers redrawn from the fitted
 * function at the same stimuli, refitted). Data that cannot define a function (too few trials,
 * one level, one answer) returns a PsychometricFailure instead of NaN. */
export function fitPsychometric(trials: readonly PsychometricTrial[], options: PsychometricOptions = {}): PsychometricResult {
  const shape = options.shape ?? 'gaussian';
  const maxLapse = options.maxLapse ?? 0.1;
  const resamples = options.resamples ?? 300;
  const level = options.level ?? 0.95;
  if (!(maxLapse > 0 && maxLapse < 1)) throw new RangeError(`maxLapse ${maxLapse} must lie in (0, 1)`);
  if (!(level > 0 && level < 1)) throw new RangeError(`level ${level} must lie in (0, 1)`);
  if (!Number.isInteger(resamples) || resamples < 0) throw new RangeError(`resamples ${resamples} must be a whole number ≥ 0`);
  const failure = checkTrials(trials, options.minTrials ?? 10);
  if (failure) return failure;

  const levels = groupByLevel(trials);
  const box = searchBox(levels, maxLapse);
  const fit = maximizeLikelihood(shape, levels, levels.heavier, box, gridStart(shape, levels, box), true);
  const perSigma = jndPerSigma(shape);
  const result: PsychometricFit = {
    ok: true,
    shape,
    ...fit.parameters,
    jnd: perSigma * fit.parameters.sigma,
    jndDefinition: JND_DEFINITION,
    logLikelihood: fit.logLikelihood,
    ci: null,
    converged: fit.converged,
    trials: trials.length,
    levels: levels.stimulus.length,
  };
  if (resamples === 0) return result;

  const uniform = seededUniform(options.seed ?? 1);
  const pses: number[] = [];
  const jnds: number[] = [];
  const redrawn = new Float64Array(levels.stimulus.length);
  for (let r = 0; r < resamples; r++) {
    for (let i = 0; i < levels.stimulus.length; i++) {
      const p = probabilityHeavier(shape, fit.parameters, levels.stimulus[i]);
      let heavier = 0;
      for (let t = 0; t < levels.count[i]; t++) if (uniform() < p) heavier += 1;
      redrawn[i] = heavier;
    }
    const refit = maximizeLikelihood(shape, levels, redrawn, box, fit.parameters, false);
    pses.push(refit.parameters.pse);
    jnds.push(perSigma * refit.parameters.sigma);
  }
  result.ci = {
    pse: biasCorrectedInterval(pses, result.pse, level),
    jnd: biasCorrectedInterval(jnds, result.jnd, level),
    level,
    resamples,
  };
  return result;
}

/** The bias-corrected percentile interval: with a few dozen trials the ML slope is too steep
 * (JND too small) and its bootstrap copies more so; shifting the percentiles by the share of
 * copies below the estimate undoes that, where the plain percentile interval misses high. */
function biasCorrectedInterval(values: number[], estimate: number, level: number): [number, number] {
  const sorted = values.slice().sort((a, b) => a - b);
  const n = sorted.length;
  const below = sorted.filter((v) => v < estimate).length + 0.5 * sorted.filter((v) => v === estimate).length;
  const share = Math.min(1 - 0.5 / n, Math.max(0.5 / n, below / n));
  const bias = sigmoidQuantile('gaussian', share);
  const z = sigmoidQuantile('gaussian', (1 - level) / 2);
  return [percentile(sorted, sigmoid('gaussian', 2 * bias + z)), percentile(sorted, sigmoid('gaussian', 2 * bias - z))];
}
