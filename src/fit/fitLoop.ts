/** The fitting loop of Section 6.1/6.5: Adam on the latent code against the skin L1 loss,
 * with the paper viewer's settings and stopping rules, and one addition: backtracking.
 *
 * Adam's first steps are sign-like: with bias-corrected moments the first update moves every
 * latent by the full learning rate (0.075 σ in each of ~100 latents at once). From a start that
 * is already close, as the skin encoder's is, that step overshoots, the loss rises more than
 * 10 % above the start, and the paper's rule would end the fit there, at the start code. So a
 * rise instead sends the fit back to the best code with a fresh Adam state and half the
 * learning rate, and it steps again from there; only when even the shortest step
 * (`maxStepHalvings` halvings) makes the loss worse does it stop.
 *
 * And the step falls: the update after evaluation e is taken at lr × (1 − (e + 1) / maxSteps),
 * zero by the last. Adam's normalized steps keep their length wherever the gradient is small,
 * so a fit at a constant rate wanders along the latents that hardly change the skin and ends
 * wherever its stopping rule catches it: the same scan moved by a rounding error then fitted
 * to a body 0.2–1.4 mm away. With a falling step the fit settles, and a fixed count of
 * evaluations (no stop on a small improvement, a threshold that a rounding error can cross)
 * makes the same scan, moved or turned, fit to the same body within 0.02 mm. A Python mirror of this loop
 * (training/) follows the same order of checks and the same counting, so that the browser's
 * fit and the Python benchmark's agree.
 *
 * The loss and its gradient come from a callback (the worker runs fit.onnx; tests pass small
 * pure objectives), so the loop itself is pure and testable. */
import { adamStep, createAdamState, PAPER_ADAM, type AdamSettings } from './adam';

export interface LossAndGradient {
  loss: number;
  gradient: ArrayLike<number>;
}

export type Objective = (code: Float32Array) => Promise<LossAndGradient>;

export interface FitSettings {
  adam: AdamSettings;
  /** Evaluations of the objective at most (the paper: 100 steps). */
  maxSteps: number;
  /** Stop when the loss improved by less than this fraction of the previous loss (0.15 %). */
  minRelativeImprovement: number;
  /** A loss this fraction above the best so far (10 %) is a rise: the step was too long. */
  maxRelativeRise: number;
  /** How often a rise may halve the learning rate and step again from the best code before
   * the fit stops ('step-size'); 0 is the paper's loop, which stops at the first rise. */
  maxStepHalvings: number;
  /** The learning rate falls linearly to zero over maxSteps (the browser's loop) or stays. */
  fallingStep: boolean;
  /** After every step each entry is clamped to ±this (the code's range, in its units; Infinity:
   * unbounded), so that the fit searches only where its answer may lie and the best code it
   * keeps is one the page can hold. */
  bound?: number;
}

/** The paper viewer's loop: it stops for good at the first rise. */
export const PAPER_FIT: FitSettings = { adam: PAPER_ADAM, maxSteps: 100, minRelativeImprovement: 0.0015, maxRelativeRise: 0.1,
  maxStepHalvings: 0, fallingStep: false };

/** The browser's loop: the paper's Adam, up to 6 halvings of the step where the loss rose (the
 * shortest step then 0.075 / 64 ≈ 0.0012 σ per latent), and 30 evaluations per fit at a falling
 * step. On the shifted fit benchmark's female bodies, 30 evaluations gave the same skin error
 * as 50 (4.57 mm median) and a better skeleton (9.5 against 10.6 mm): past the skin's fit the
 * fit trades skeleton for tissue (docs/notes/fit-benchmark.md). */
export const BROWSER_FIT: FitSettings = { ...PAPER_FIT, maxSteps: 30, minRelativeImprovement: 0, maxStepHalvings: 6,
  fallingStep: true };

/** Why a fit ended: the loss no longer fell ('converged'); even the shortest step made it worse
 * ('step-size'); the evaluations ran out ('max-steps'); the loss at the start was not finite
 * ('diverged'); or it was cancelled. */
export type StopReason = 'converged' | 'step-size' | 'max-steps' | 'diverged' | 'cancelled';

export interface FitProgress {
  step: number;
  maxSteps: number;
  loss: number;
  bestLoss: number;
}

export interface FitResult {
  /** The code with the lowest loss seen (not necessarily the last). */
  code: Float32Array;
  loss: number;
  /** Evaluations of the objective. */
  steps: number;
  stopReason: StopReason;
  losses: number[];
  /** Halvings of the learning rate after a rise. */
  stepHalvings: number;
}

export interface FitControl {
  onProgress?: (progress: FitProgress) => void;
  /** Checked before every step; the best code so far is returned when it is set. */
  isCancelled?: () => boolean;
}

function clampTo(code: Float32Array, bound = Infinity): void {
  if (bound === Infinity) return;
  for (let i = 0; i < code.length; i++) code[i] = Math.min(bound, Math.max(-bound, code[i]));
}

export async function fitCode(initial: Float32Array, objective: Objective, settings: FitSettings = BROWSER_FIT,
  control: FitControl = {}): Promise<FitResult> {
  let code = initial.slice();
  let state = createAdamState(code.length);
  let learningRate = settings.adam.learningRate;
  let halvings = 0;
  let best = initial.slice();
  let bestLoss = Infinity;
  let bestGradient: Float64Array | null = null;
  let previous = Infinity;
  const losses: number[] = [];
  let stopReason: StopReason = 'max-steps';
  const fall = (evaluation: number): number => (settings.fallingStep ? 1 - (evaluation + 1) / settings.maxSteps : 1);
  for (let evaluation = 0; evaluation < settings.maxSteps; evaluation++) {
    if (control.isCancelled?.()) {
      stopReason = 'cancelled';
      break;
    }
    const { loss, gradient } = await objective(code);
    losses.push(loss);
    if (Number.isFinite(loss) && loss < bestLoss) {
      bestLoss = loss;
      best = code.slice();
      bestGradient = Float64Array.from(gradient);
    }
    control.onProgress?.({ step: evaluation + 1, maxSteps: settings.maxSteps, loss, bestLoss });
    const rose = !Number.isFinite(loss) || loss > bestLoss * (1 + settings.maxRelativeRise);
    if (rose) {
      // Not even the start had a finite loss: there is no best code to step back to.
      if (bestGradient === null) {
        stopReason = 'diverged';
        break;
      }
      if (halvings === settings.maxStepHalvings) {
        stopReason = 'step-size';
        break;
      }
      // Back to the best code, a fresh Adam (its first step is sign-like again) at half the
      // learning rate, and a shorter step from there with the best code's own gradient.
      halvings++;
      learningRate /= 2;
      code = best.slice();
      state = createAdamState(code.length);
      previous = bestLoss;
      adamStep(code, bestGradient, state, { ...settings.adam, learningRate: learningRate * fall(evaluation) });
      clampTo(code, settings.bound);
      continue;
    }
    const improvement = (previous - loss) / previous;
    if (improvement >= 0 && improvement < settings.minRelativeImprovement) {
      stopReason = 'converged';
      break;
    }
    previous = loss;
    if (evaluation + 1 < settings.maxSteps) {
      adamStep(code, gradient, state, { ...settings.adam, learningRate: learningRate * fall(evaluation) });
      clampTo(code, settings.bound);
    }
  }
  return { code: best, loss: bestLoss, steps: losses.length, stopReason, losses, stepHalvings: halvings };
}
