/** The shape step of registration: a few Adam steps on the model's code over fit.onnx (the
 * weighted mean L1 distance of the decoded rest skin to per-vertex rest targets), in σ units and
 * inside the latents' range as the page's own scan fit keeps it (src/fit/scanFit.ts). The Adam
 * state lives across the registration's iterations: the targets move little from one to the
 * next, and a fresh state would make every first step sign-like again. */
import { adamStep, createAdamState, type AdamSettings, type AdamState } from '../adam';
import type { FitModel } from '../fitModel';
import { LATENT_LIMIT_SIGMAS } from '../../model/latentSpace';

/** A hair inside the range, as scanFit.ts: the float32 code lands inside it after conversion. */
export const UNIT_BOUND = LATENT_LIMIT_SIGMAS * (1 - 1e-6);

export class ShapeSearch {
  /** The code in σ units. */
  units: Float32Array;
  private state: AdamState;

  constructor(private readonly model: FitModel, startUnits: Float32Array, private readonly adam: AdamSettings) {
    this.units = ShapeSearch.clamped(startUnits);
    this.state = createAdamState(startUnits.length);
  }

  static clamped(units: ArrayLike<number>): Float32Array {
    return Float32Array.from(units, (u) => Math.min(UNIT_BOUND, Math.max(-UNIT_BOUND, u)));
  }

  get code(): Float32Array {
    return this.model.units.toCode(this.units);
  }

  /** fit.onnx at a code in units: the loss and its gradient over the units (σ ∂L/∂z). */
  async evaluate(units: Float32Array, targets: Float32Array, weights: Float32Array): Promise<{ loss: number; gradient: Float32Array }> {
    const { loss, gradient } = await this.model.lossAndGradient(this.model.units.toCode(units), targets, weights);
    const sigma = this.model.units.sigma;
    return { loss, gradient: Float32Array.from(gradient, (g, i) => g * sigma[i]) };
  }

  /** Starts again from other units (the encoder's jump): a fresh Adam state. */
  jumpTo(units: Float32Array): void {
    this.units = ShapeSearch.clamped(units);
    this.state = createAdamState(units.length);
  }

  /** One Adam step from a gradient evaluated at the current units, at `rate` times the
   * settings' learning rate. */
  step(gradient: Float32Array, rate = 1): void {
    adamStep(this.units, gradient, this.state, { ...this.adam, learningRate: rate * this.adam.learningRate });
    this.units = ShapeSearch.clamped(this.units);
  }
}
