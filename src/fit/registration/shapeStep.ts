/** The shape steps of registration on the model's code over fit.onnx (the weighted mean L1
 * distance of the decoded rest skin to per-vertex rest targets), in σ units and inside the
 * latents' range as the page's own scan fit keeps it (src/fit/scanFit.ts). Two kinds:
 *
 * - coarse steps (`step`): one Adam step per iteration with a state that lives across the
 *   iterations, so that momentum carries the code a long way from the mean body while the
 *   targets move little from one iteration to the next;
 * - a settling fit (`fit`): the targets frozen, the page's fit loop (fitLoop.ts) from the better
 *   of the current code and, where asked, the skin encoder's code of the targets. It keeps the
 *   best code it evaluates, halves its step after a rise and lets it fall to zero, so it never
 *   leaves the targets worse explained than it found them. Adam's normalized steps move every
 *   latent by the learning rate however small the gradient, so the coarse steps alone walk away
 *   from a fit that is already good: from the true body's own code and pose, three of them took
 *   the rest skin from 2.8 to 15 mm median error, where the settling fit keeps it at 2.8 mm. */
import { adamStep, createAdamState, type AdamSettings, type AdamState } from '../adam';
import { BROWSER_FIT, fitCode, type FitSettings } from '../fitLoop';
import type { FitModel } from '../fitModel';
import { LATENT_LIMIT_SIGMAS } from '../../model/latentSpace';

/** A hair inside the range, as scanFit.ts: the float32 code lands inside it after conversion. */
export const UNIT_BOUND = LATENT_LIMIT_SIGMAS * (1 - 1e-6);

export interface ShapeStepResult {
  /** The loss of the code kept (m; NaN when cancelled first) and the fit.onnx calls spent. */
  loss: number;
  evaluations: number;
  /** Whether the encoder's code was the better start. */
  encoderKept: boolean;
}

export class ShapeSearch {
  /** The code in σ units. */
  units: Float32Array;
  private state: AdamState;

  constructor(private readonly model: FitModel, startUnits: Float32Array, private readonly adam: AdamSettings,
    private readonly settings: FitSettings = BROWSER_FIT) {
    this.units = ShapeSearch.clamped(startUnits);
    this.state = createAdamState(startUnits.length);
  }

  /** fit.onnx at a code in units: the loss and its gradient over the units (σ ∂L/∂z). */
  async evaluate(units: Float32Array, targets: Float32Array, weights: Float32Array): Promise<{ loss: number; gradient: Float32Array }> {
    const { loss, gradient } = await this.model.lossAndGradient(this.model.units.toCode(units), targets, weights);
    const sigma = this.model.units.sigma;
    return { loss, gradient: Float32Array.from(gradient, (g, i) => g * sigma[i]) };
  }

  /** One coarse Adam step from a gradient evaluated at the current units, at `rate` times the
   * learning rate; its state lives on across calls. */
  step(gradient: Float32Array, rate = 1): void {
    adamStep(this.units, gradient, this.state, { ...this.adam, learningRate: rate * this.adam.learningRate });
    this.units = ShapeSearch.clamped(this.units);
  }

  static clamped(units: ArrayLike<number>): Float32Array {
    return Float32Array.from(units, (u) => Math.min(UNIT_BOUND, Math.max(-UNIT_BOUND, u)));
  }

  get code(): Float32Array {
    return this.model.units.toCode(this.units);
  }

  /** Starts again from other units (the encoder's code of a whole skin). */
  jumpTo(units: Float32Array): void {
    this.units = ShapeSearch.clamped(units);
    this.state = createAdamState(units.length);
  }

  /** Fits the code to rest targets (3N) with weights (N, 0: no target) in at most `maxSteps`
   * fit.onnx calls; with `tryEncoder` the encoder's code of the targets is the start where it
   * explains them better. `isCancelled` is checked before each call. */
  async fit(targets: Float32Array, weights: Float32Array, maxSteps: number, tryEncoder: boolean,
    isCancelled?: () => boolean): Promise<ShapeStepResult> {
    const objective = this.model.units.objectiveInUnits((code) => this.model.lossAndGradient(code, targets, weights));
    let start = this.units;
    let encoderKept = false;
    let evaluations = 0;
    if (tryEncoder) {
      const encoded = ShapeSearch.clamped(this.model.units.toUnits((await this.model.start(targets)).code));
      if (isCancelled?.()) return { loss: NaN, evaluations, encoderKept };
      const here = (await objective(this.units)).loss;
      evaluations++;
      if (isCancelled?.()) return { loss: NaN, evaluations, encoderKept };
      const there = (await objective(encoded)).loss;
      evaluations++;
      if (isCancelled?.()) return { loss: NaN, evaluations, encoderKept };
      if (there < here) { start = encoded; encoderKept = true; }
    }
    const result = await fitCode(start, objective, { ...this.settings, maxSteps, bound: UNIT_BOUND }, { isCancelled });
    this.units = ShapeSearch.clamped(result.code);
    this.state = createAdamState(this.units.length);
    return { loss: result.loss, evaluations: evaluations + result.steps, encoderKept };
  }
}
