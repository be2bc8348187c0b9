/** Adam over a latent code, as torch.optim.Adam does it: weight decay is L2 added to the
 * gradient (not decoupled AdamW), bias-corrected moments, eps outside the square root. The
 * paper's viewer fits with lr 0.075, betas (0.5, 0.5), weight decay 7.5e-5 (Section 6.5). */

export interface AdamSettings {
  learningRate: number;
  beta1: number;
  beta2: number;
  weightDecay: number;
  epsilon: number;
}

export const PAPER_ADAM: AdamSettings = { learningRate: 0.075, beta1: 0.5, beta2: 0.5, weightDecay: 7.5e-5, epsilon: 1e-8 };

export interface AdamState {
  step: number;
  m: Float64Array;
  v: Float64Array;
}

export function createAdamState(size: number): AdamState {
  return { step: 0, m: new Float64Array(size), v: new Float64Array(size) };
}

/** One update of `params` in place from `gradient` (the weight decay term is added here). */
export function adamStep(params: Float32Array, gradient: ArrayLike<number>, state: AdamState, settings: AdamSettings): void {
  const { learningRate, beta1, beta2, weightDecay, epsilon } = settings;
  state.step++;
  const correction1 = 1 - beta1 ** state.step;
  const correction2 = 1 - beta2 ** state.step;
  for (let i = 0; i < params.length; i++) {
    const g = gradient[i] + weightDecay * params[i];
    state.m[i] = beta1 * state.m[i] + (1 - beta1) * g;
    state.v[i] = beta2 * state.v[i] + (1 - beta2) * g * g;
    const mHat = state.m[i] / correction1;
    const vHat = state.v[i] / correction2;
    params[i] -= (learningRate * mHat) / (Math.sqrt(vHat) + epsilon);
  }
}
