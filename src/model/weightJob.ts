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

/** A fitted person: the skin detail each decoding gains (X − g(z̃)), and her skin as shown at a
 * code (the delta edit and the post-processing). */
export interface WeightPerson {
  detail: Float32Array;
  shownSkin(code: Float32Array): Promise<Float32Array>;
}

/** How the page shows a code's body: as a fitted person, or a model body with or without the
 * collision step (its push-out adds volume where a thin body's skin meets the skeleton). */
export type WeightShown = { person: WeightPerson } | { settledSkin: ((code: Float32Array) => Promise<Float32Array>) | null };

export class WeightJobs {
  private direction: Float64Array | null = null;
  private path: { base: Float32Array; key: unknown; path: Promise<WeightPath> } | null = null;

  constructor(private readonly runtime: WeightRuntime) {}

  /** Answers one dial value on `baseCode`'s body as `shown` shows it. */
  async answer(requestId: number, baseCode: Float32Array, percent: number, shown: WeightShown): Promise<WeightAnswer> {
    const started = performance.now();
    try {
      const person = 'person' in shown ? shown.person : null;
      const shownSkin = person ? person.shownSkin : 'settledSkin' in shown ? shown.settledSkin : null;
      // One path per base body and way of showing it (a person's detail array is one per fit).
      const key = person ? person.detail : shownSkin ? 'settled' : 'decoded';
      let held = this.path;
      let buildMs = 0;
      if (!held || held.key !== key || !sameCode(held.base, baseCode)) {
        const pending = WeightPath.build(baseCode.slice(), this.runtime.info.latents, this.directionOf(this.runtime.info.latents),
          this.sizeOf(person?.detail ?? null), shownSkin ? this.measured(shownSkin) : null);
        held = { base: baseCode.slice(), key, path: pending };
        this.path = held;
        pending.catch(() => {
          if (this.path?.path === pending) this.path = null;
        });
        await pending;
        buildMs = performance.now() - started;
      }
      const path = await held.path;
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

  private measured(skinOf: (code: Float32Array) => Promise<Float32Array>): SizeOf {
    return async (code) => {
      const skin = await skinOf(code);
      return { volumeM3: enclosedVolume(skin, this.runtime.faces), heightM: standingHeight(skin) };
    };
  }

  private sizeOf(detail: Float32Array | null): SizeOf {
    return this.measured(async (code) => {
      const skin = await this.runtime.decodeSkin(code);
      if (detail) for (let i = 0; i < skin.length; i++) skin[i] += detail[i];
      return skin;
    });
  }
}

function sameCode(a: Float32Array, b: Float32Array): boolean {
  return a.length === b.length && a.every((value, i) => value === b[i]);
}
