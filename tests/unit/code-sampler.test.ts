/** Random bodies keep the training codes' correlation: the Cholesky factor, the bundle's packed
 * correlation and its checks, and on the bundle, draws whose latents each spread by k σ, whose
 * correlations are the codes', and which lie as far out as training bodies do (drawn latent by
 * latent they lay about nine times farther). */
import { describe, expect, it } from 'vitest';
import type { LatentInfo, ModelInfo } from '../../src/model/bundleTypes';
import { choleskyLower, codeSampler, sampleCode, seededUniform, unpackCorrelation } from '../../src/model/latentSpace';
import { hasBundleFile, readBundleJson, sexes } from './bundleFiles';

const packed = (lower: number[], size: number) => ({ size, lower_f32_base64: Buffer.from(new Float32Array(lower).buffer).toString('base64') });

describe('the Cholesky factor', () => {
  it('gives back a positive definite matrix, and floors the pivots of a singular one', () => {
    const n = 5;
    let state = 9;
    const random = () => ((state = (state * 1664525 + 1013904223) >>> 0) / 2 ** 32) - 0.5;
    const m = Array.from({ length: n * n }, random);
    const a = new Float64Array(n * n);
    for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) for (let k = 0; k < n; k++) a[i * n + j] += m[i * n + k] * m[j * n + k];
    const l = choleskyLower(a, n);
    for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) {
      let s = 0;
      for (let k = 0; k < n; k++) s += l[i * n + k] * l[j * n + k];
      expect(s).toBeCloseTo(a[i * n + j], 10);
      if (j > i) expect(l[i * n + j]).toBe(0);
    }
    // Two identical latents (correlation 1): the factor exists and reproduces the matrix.
    const singular = Float64Array.from([1, 1, 1, 1]);
    const f = choleskyLower(singular, 2);
    expect(Array.from(f).every(Number.isFinite)).toBe(true);
    expect(f[2] * f[2] + f[3] * f[3]).toBeCloseTo(1, 6);
  });
});

describe('the bundle\'s code correlation', () => {
  it('unpacks the lower triangle symmetrically', () => {
    const full = unpackCorrelation(packed([1, 0.5, 1, -0.25, 0.125, 1], 3), 3);
    expect(Array.from(full)).toEqual([1, 0.5, -0.25, 0.5, 1, 0.125, -0.25, 0.125, 1]);
  });

  it.each([
    ['another size', packed([1, 0, 1], 2), /2 × 2, the code has 3/],
    ['too few entries', packed([1, 0.5, 1, 0.2], 3), /holds 4 entries.*has 6/],
    ['a non-finite entry', packed([1, 0.5, 1, NaN, 0, 1], 3), /non-finite/],
  ])('rejects %s', (_, correlation, message) => {
    expect(() => unpackCorrelation(correlation, 3)).toThrow(message);
  });
});

describe.each(sexes.filter((sex) => hasBundleFile(`${sex}/model.json`)
  && Boolean(readBundleJson<ModelInfo>(`${sex}/model.json`).code_correlation)))('random %s bodies', (sex) => {
  const info = readBundleJson<ModelInfo>(`${sex}/model.json`);
  const sampler = codeSampler(info.latents, info.code_correlation)!;
  const full = unpackCorrelation(info.code_correlation!, info.latents.length);
  const size = info.latents.length;

  it.each([['all', 1], ['soft', 2], ['skeleton', 3]] as const)('of %s at %dσ: each latent spreads by that many σ, with the codes\' correlations, at the codes\' distance', (group, spread) => {
    const base = info.latents.map((latent: LatentInfo) => latent.mean + 0.3 * latent.sigma);
    const draws = Array.from({ length: 3000 }, (_, k) => sampleCode(info.latents, base, spread, group, seededUniform(40_000 + k), sampler));
    const indices = Array.from(sampler[group].indices);
    for (let i = 0; i < size; i++) if (!indices.includes(i)) expect(draws.every((d) => d[i] === base[i])).toBe(true);
    const units = draws.map((d) => indices.map((i) => (d[i] - info.latents[i].mean) / info.latents[i].sigma));
    const n = indices.length;
    const std = (a: number) => Math.sqrt(units.reduce((s, u) => s + u[a] * u[a], 0) / units.length);
    let worstStd = 0, worstCorrelation = 0;
    for (let a = 0; a < n; a++) {
      worstStd = Math.max(worstStd, Math.abs(std(a) / spread - 1));
      for (let b = 0; b < a; b++) {
        const c = units.reduce((s, u) => s + u[a] * u[b], 0) / units.length / (std(a) * std(b));
        worstCorrelation = Math.max(worstCorrelation, Math.abs(c - full[indices[a] * size + indices[b]]));
      }
    }
    // 3,000 draws: sampling error of a std about 1.3 %, of a correlation about 0.02 (1σ).
    expect(worstStd).toBeLessThan(0.06);
    expect(worstCorrelation).toBeLessThan(0.1);
    // Mahalanobis distance² in the group, in (spread σ) units: n on average, as for the codes.
    const draw = sampleCode(info.latents, base, spread, group, seededUniform(7), sampler);
    const independent = sampleCode(info.latents, base, spread, group, seededUniform(7));
    const mahalanobis = (code: number[]) => {
      const l = sampler[group].factor;
      const y = new Float64Array(n); // solve L y = u
      for (let a = 0; a < n; a++) {
        let s = (code[indices[a]] - info.latents[indices[a]].mean) / info.latents[indices[a]].sigma / spread;
        for (let b = 0; b < a; b++) s -= l[a * n + b] * y[b];
        y[a] = s / l[a * n + a];
      }
      return y.reduce((s, v) => s + v * v, 0);
    };
    console.log(`${sex} ${group} ${spread}σ: std off by ≤ ${(100 * worstStd).toFixed(1)} %, correlation by ≤ ${worstCorrelation.toFixed(3)}; `
      + `Mahalanobis² ${mahalanobis(draw).toFixed(0)} (${n} latents), drawn latent by latent ${mahalanobis(independent).toFixed(0)}`);
    expect(mahalanobis(draw)).toBeLessThan(2 * n);
    expect(mahalanobis(independent)).toBeGreaterThan(5 * n);
  });

  it('are the same for the same seed', () => {
    const one = sampleCode(info.latents, info.mean_code, 2, 'soft', seededUniform(5), sampler);
    expect(sampleCode(info.latents, info.mean_code, 2, 'soft', seededUniform(5), sampler)).toEqual(one);
    expect(sampleCode(info.latents, info.mean_code, 2, 'soft', seededUniform(6), sampler)).not.toEqual(one);
  });
});
