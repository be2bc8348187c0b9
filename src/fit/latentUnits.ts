/** The latent code in sigma units, u = (z − mean) / σ, with the mean and σ of the training
 * codes from model.json. Adam fits u, not z: the paper's lr 0.075 is then a step of 0.075 σ in
 * every latent whatever scale the network gave it, and weight decay pulls toward the mean
 * body. training/evaluation/fitting.py (the model report) and training/benchmark/bundle_fit.py
 * (the fit benchmark) fit in the same units. */
import type { Objective } from './fitLoop';

export class LatentUnits {
  constructor(readonly mean: Float32Array, readonly sigma: Float32Array) {
    if (mean.length !== sigma.length) throw new Error(`latent mean has ${mean.length} entries, sigma ${sigma.length}`);
    if (sigma.some((s) => !(s > 0))) throw new Error('every latent sigma must be positive');
  }

  static fromLatents(latents: readonly { mean: number; sigma: number }[]): LatentUnits {
    return new LatentUnits(Float32Array.from(latents, (l) => l.mean), Float32Array.from(latents, (l) => l.sigma));
  }

  toUnits(code: ArrayLike<number>): Float32Array {
    return Float32Array.from(this.mean, (m, i) => (code[i] - m) / this.sigma[i]);
  }

  toCode(units: ArrayLike<number>): Float32Array {
    return Float32Array.from(this.mean, (m, i) => m + this.sigma[i] * units[i]);
  }

  /** The objective over u: same loss, gradient by the chain rule ∂L/∂u = σ ∂L/∂z. */
  objectiveInUnits(objective: Objective): Objective {
    return async (units) => {
      const { loss, gradient } = await objective(this.toCode(units));
      return { loss, gradient: Float32Array.from(this.sigma, (s, i) => s * gradient[i]) };
    };
  }
}
