/** The fitting loop of Section 6.1/6.5: Adam on the latent code against the skin L1 loss,
 * with the paper viewer's stopping rules. The loss and its gradient come from a callback (the
 * worker runs fit.onnx; tests pass a toy decoder), so the loop itself is pure and testable. */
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
  /** Stop when the loss is this fraction above the best so far (10 %). */
  maxRelativeRise: number;
}

export const PAPER_FIT: FitSettings = { adam: PAPER_ADAM, maxSteps: 100, minRelativeImprovement: 0.0015, maxRelativeRise: 0.1 };

export type StopReason = 'converged' | 'diverged' | 'max-steps' | 'cancelled';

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
  steps: number;
  stopReason: StopReason;
  losses: number[];
}

export interface FitControl {
  onProgress?: (progress: FitProgress) => void;
  /** Checked before every step; the best code so far is returned when it is set. */
  isCancelled?: () => boolean;
}

export async function fitCode(initial: Float32Array, objective: Objective, settings: FitSettings = PAPER_FIT,
  control: FitControl = {}): Promise<FitResult> {
  const code = initial.slice();
  const state = createAdamState(code.length);
  let best = initial.slice();
  let bestLoss = Infinity;
  let previous = Infinity;
  const losses: number[] = [];
  let stopReason: StopReason = 'max-steps';
  for (let step = 0; step < settings.maxSteps; step++) {
    if (control.isCancelled?.()) {
      stopReason = 'cancelled';
      break;
    }
    const { loss, gradient } = await objective(code);
    losses.push(loss);
    if (!Number.isFinite(loss)) {
      stopReason = 'diverged';
      break;
    }
    if (loss < bestLoss) {
      bestLoss = loss;
      best = code.slice();
    }
    control.onProgress?.({ step: step + 1, maxSteps: settings.maxSteps, loss, bestLoss });
    if (loss > bestLoss * (1 + settings.maxRelativeRise)) {
      stopReason = 'diverged';
      break;
    }
    const improvement = (previous - loss) / previous;
    if (improvement >= 0 && improvement < settings.minRelativeImprovement) {
      stopReason = 'converged';
      break;
    }
    previous = loss;
    if (step + 1 < settings.maxSteps) adamStep(code, gradient, state, settings.adam);
  }
  return { code: best, loss: bestLoss, steps: losses.length, stopReason, losses };
}
