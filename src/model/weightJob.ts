/** The weight dial's work in the model worker: one path per base body (and per fitted person,
 * whose skin detail every decoding gains, Eq. 11), kept while the dial turns on that body. */
import { enclosedVolume, standingHeight } from '../geometry/bodyMetrics';
import type { LatentInfo, ModelInfo } from './bundleTypes';
import { unpackCorrelation } from './latentSpace';
import type { WeightAnswer } from './protocol';
import { populationWeightDirection, WeightPath, type BodySize, type SizeOf } from './weightPath';

/** What a weight job needs of the worker: the model's latents and correlation, a skin-only
 * decode, the faces, and the person's skin detail when a fit is held. */
export interface WeightRuntime {
  info: ModelInfo;
  faces: Uint32Array;
  decodeSkin(code: Float32Array): Promise<Float32Array>;
}

/** A fitted person: the skin detail each decoding gains (X − g(z̃)), and her skin as shown at a
 * code (the delta edit and the post-processing, whose push-out adds volume where a thinner
 * body meets her skeleton). */
export interface WeightPerson {
  detail: Float32Array;
  shownSkin(code: Float32Array): Promise<Float32Array>;
}

/** Corrections of a person's dial value on her skin as shown, at most, and their tolerance. */
const SHOWN_CORRECTIONS = 3;
const SHOWN_TOLERANCE_PCT = 0.1;

export class WeightJobs {
  private direction: Float64Array | null = null;
  private path: { base: Float32Array; detail: Float32Array | null; path: Promise<WeightPath>; shownBase: Promise<BodySize> | null } | null = null;

  constructor(private readonly runtime: WeightRuntime) {}

  /** Answers one dial value on `baseCode`'s body (the fitted person's when `person` is given). */
  async answer(requestId: number, baseCode: Float32Array, percent: number, person: WeightPerson | null): Promise<WeightAnswer> {
    const started = performance.now();
    try {
      const detail = person?.detail ?? null;
      let held = this.path;
      let buildMs = 0;
      if (!held || held.detail !== detail || !sameCode(held.base, baseCode)) {
        const pending = WeightPath.build(baseCode.slice(), this.runtime.info.latents, this.directionOf(this.runtime.info.latents), this.sizeOf(detail));
        held = { base: baseCode.slice(), detail, path: pending, shownBase: null };
        this.path = held;
        pending.catch(() => {
          if (this.path?.path === pending) this.path = null;
        });
        await pending;
        buildMs = performance.now() - started;
      }
      const path = await held.path;
      let solution = await path.solve(percent);
      if (person && percent !== 0) {
        // The path measures the person before her post-processing; what is shown is after it.
        // The value asked of the path moves by the shown error until they agree.
        held.shownBase ??= this.shownSize(person, baseCode);
        const base = await held.shownBase;
        let target = percent;
        let best = solution;
        for (let correction = 0; ; correction++) {
          const shown = await this.shownSize(person, solution.code);
          const shownPercent = 100 * (shown.volumeM3 / shown.heightM ** 2 / (base.volumeM3 / base.heightM ** 2) - 1);
          solution = { ...solution, reachedPercent: shownPercent, statureChangeMm: 1000 * (shown.heightM - base.heightM) };
          if (correction === 0 || Math.abs(shownPercent - percent) < Math.abs(best.reachedPercent - percent)) best = solution;
          if (Math.abs(shownPercent - percent) <= SHOWN_TOLERANCE_PCT || correction === SHOWN_CORRECTIONS) break;
          target += percent - shownPercent;
          const next = await path.solve(target);
          solution = { ...next, askedPercent: percent, evaluations: solution.evaluations + next.evaluations };
        }
        solution = best;
      }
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

  private async shownSize(person: WeightPerson, code: Float32Array): Promise<BodySize> {
    const skin = await person.shownSkin(code);
    return { volumeM3: enclosedVolume(skin, this.runtime.faces), heightM: standingHeight(skin) };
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
