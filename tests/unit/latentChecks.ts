/** Test-side check of the model range every state shown must lie in (latentSpace.latentRange). */
import type { LatentInfo } from '../../src/model/bundleTypes';
import { latentRange } from '../../src/model/latentSpace';

export function codeInRange(code: readonly number[], latents: readonly LatentInfo[]): boolean {
  return code.length === latents.length && latents.every((latent, i) => {
    const { low, high } = latentRange(latent);
    return Number.isFinite(code[i]) && code[i] >= low && code[i] <= high;
  });
}
