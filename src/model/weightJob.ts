/** The weight dial's work in the model worker: one path per base body (and per fitted person,
 * whose skin detail every decoding gains, Eq. 11), kept while the dial turns on that body. */
import { enclosedVolume, standingHeight } from '../geometry/bodyMetrics';
import type { LatentInfo, ModelInfo } from './bundleTypes';
import { unpackCorrelation } from './latentSpace';
import type { WeightAnswer } from './protocol';
import { populationWeightDirection, WeightPath, type SizeOf } from './weightPath';

/** What a weight job needs of the worker: the model's latents and correlation, a skin-only
 * decode, the faces, and the person's skin detail when a fit is held. */
export interface WeightRuntime {
  info: ModelInfo;
  faces: Uint32Array;
  decodeSkin(code: Float32Array): Promise<Float32Array>;
}

export class WeightJobs {
  private direction: Float64Array | null = null;
  private path: { base: Float32Array; detail: Float32Array | null; path: Promise<WeightPath>; buildMs: number } | null = null;

  constructor(private readonly runtime: WeightRuntime) {}

  /** Answers one dial value on `baseCode`'s body (the fitted person's when `detail` is given). */
  async answer(requestId: number, baseCode: Float32Array, percent: number, detail: Float32Array | null): Promise<WeightAnswer> {
    const started = performance.now();
    try {
      const held = this.path;
      let path: WeightPath;
      let buildMs = 0;
      if (held && held.detail === detail && sameCode(held.base, baseCode)) path = await held.path;
      else {
        const pending = WeightPath.build(baseCode.slice(), this.runtime.info.latents, this.directionOf(this.runtime.info.latents), this.sizeOf(detail));
        this.path = { base: baseCode.slice(), detail, path: pending, buildMs: 0 };
        pending.catch(() => {
          if (this.path?.path === pending) this.path = null;
        });
        path = await pending;
        buildMs = performance.now() - started;
      }
      const solution = await path.solve(percent);
      return { requestId, ok: true, solution, reach: path.reach, ms: performance.now() - started, buildMs };
    } catch (error) {
      return { requestId, ok: false, failure: error instanceof Error ? error.message : String(error) };
    }
  }

  private directionOf(latents: readonly LatentInfo[]): Float64Array {
    const correlation = this.runtime.info.code_correlation;
    if (!correlation) throw new Error('this model has no code correlation, so it has no weight dial');
    this.direction ??= populationWeightDirection(latents, unpackCorrelation(correlation, latents.length));
    return this.direction;
  }

  private sizeOf(detail: Float32Array | null): SizeOf {
    const { faces } = this.runtime;
    return async (code) => {
      const skin = await this.runtime.decodeSkin(code);
      if (detail) for (let i = 0; i < skin.length; i++) skin[i] += detail[i];
      return { volumeM3: enclosedVolume(skin, faces), heightM: standingHeight(skin) };
    };
  }
}

function sameCode(a: Float32Array, b: Float32Array): boolean {
  return a.length === b.length && a.every((value, i) => value === b[i]);
}
