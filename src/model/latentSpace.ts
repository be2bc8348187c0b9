/** Latent code arithmetic: slider units (sigma, centimeters) to code units and back. A
 * measurement latent's code is (value_m - mean_m) / std_m (the model's measurement injection);
 * every latent's sigma slider is (code - mean) / sigma over the training codes. */
import type { LatentInfo, ModelInfo } from './bundleTypes';
import { decodeFloat32 } from '../io/base64';
import { centimeters, sigmas, type Centimeters, type Sigmas } from '../geometry/units';

export const toSigma = (latent: LatentInfo, code: number): Sigmas =>
  sigmas((code - latent.mean) / (latent.sigma || 1));

export const fromSigma = (latent: LatentInfo, value: Sigmas): number =>
  latent.mean + value * (latent.sigma || 1);

/** How far from its mean, in sigmas of the training codes, a latent may be set: the sliders
 * span ±4 σ and a typed value, a link or a file may go to ±6 σ. The decoder has seen nothing
 * beyond; there bodies stop looking human and the collision step loses its footing. */
export const SLIDER_SIGMAS = 4;
export const LATENT_LIMIT_SIGMAS = 6;

/** The code values a latent may take (see LATENT_LIMIT_SIGMAS). */
export function latentRange(latent: LatentInfo): { low: number; high: number } {
  const limit = LATENT_LIMIT_SIGMAS * (latent.sigma || 1);
  return { low: latent.mean - limit, high: latent.mean + limit };
}

/** The measurement a measurement latent encodes, in centimeters. */
export function codeToCentimeters(latent: LatentInfo, code: number): Centimeters {
  const m = latent.measurement;
  if (!m) throw new Error(`latent ${latent.name} is not a measurement`);
  return centimeters((m.mean_m + code * m.std_m) * 100);
}

export function centimetersToCode(latent: LatentInfo, value: Centimeters): number {
  const m = latent.measurement;
  if (!m) throw new Error(`latent ${latent.name} is not a measurement`);
  return (value / 100 - m.mean_m) / m.std_m;
}

export type LatentGroup = 'all' | 'skeleton' | 'soft';

/** A seeded uniform generator (mulberry32): random bodies are reproducible from a seed. */
export function seededUniform(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function standardNormal(uniform: () => number): number {
  const u = 1 - uniform();
  const v = uniform();
  return Math.sqrt(-2 * Math.log(u)) * Math.cos(2 * Math.PI * v);
}

/** Per latent group, the lower Cholesky factor of the training codes' correlation over the
 * group's latents (row-major, n × n): a draw L·ε keeps their correlations and gives each
 * latent unit variance. */
export type CodeSampler = Record<LatentGroup, { indices: Int32Array; factor: Float64Array }>;

/** The correlation's packed lower triangle, checked: an Error says what is wrong. */
export function unpackCorrelation(correlation: NonNullable<ModelInfo['code_correlation']>, size: number): Float64Array {
  if (correlation.size !== size) throw new Error(`code_correlation is ${correlation.size} × ${correlation.size}, the code has ${size} latents`);
  const lower = decodeFloat32(correlation.lower_f32_base64);
  if (lower.length !== (size * (size + 1)) / 2) throw new Error(`code_correlation holds ${lower.length} entries, a ${size} × ${size} lower triangle has ${(size * (size + 1)) / 2}`);
  if (!lower.every(Number.isFinite)) throw new Error('code_correlation holds a non-finite entry');
  const full = new Float64Array(size * size);
  for (let i = 0; i < size; i++) for (let j = 0; j <= i; j++) full[i * size + j] = full[j * size + i] = lower[(i * (i + 1)) / 2 + j];
  return full;
}

/** Cholesky factor of a symmetric positive semi-definite matrix (n × n, row-major); a pivot
 * that rounding leaves at or below zero (the codes have near-dependent latents, eigenvalues
 * down to 7e-4) is floored, so the factor always exists. */
export function choleskyLower(matrix: Float64Array, n: number): Float64Array {
  const l = new Float64Array(n * n);
  for (let j = 0; j < n; j++) {
    let pivot = matrix[j * n + j];
    for (let k = 0; k < j; k++) pivot -= l[j * n + k] ** 2;
    const d = Math.sqrt(Math.max(pivot, 1e-9 * Math.max(matrix[j * n + j], 1e-12)));
    l[j * n + j] = d;
    for (let i = j + 1; i < n; i++) {
      let s = matrix[i * n + j];
      for (let k = 0; k < j; k++) s -= l[i * n + k] * l[j * n + k];
      l[i * n + j] = s / d;
    }
  }
  return l;
}

/** The sampler of a model: from the bundle's correlation, or null without one (then each
 * latent is drawn on its own). */
export function codeSampler(latents: readonly LatentInfo[], correlation: ModelInfo['code_correlation']): CodeSampler | null {
  if (!correlation) return null;
  const size = latents.length;
  const full = unpackCorrelation(correlation, size);
  const block = (group: LatentGroup) => {
    const indices = Int32Array.from(latents.flatMap((latent, i) => (group === 'all' || latent.group === group ? [i] : [])));
    const n = indices.length;
    const sub = new Float64Array(n * n);
    for (let a = 0; a < n; a++) for (let b = 0; b < n; b++) sub[a * n + b] = full[indices[a] * size + indices[b]];
    return { indices, factor: choleskyLower(sub, n) };
  };
  return { all: block('all'), skeleton: block('skeleton'), soft: block('soft') };
}

/** A random body at `spread` sigmas: the latents of the group are drawn from N(mean, (spread
 * σ)² R) with R their training codes' correlation (`sampler`), so each one spreads by spread σ
 * and they keep their correlations (drawn one by one, a 1σ body lay about nine times farther
 * out than a training body, where the two decoders disagree); without a sampler each latent is
 * drawn on its own. Latents outside the group keep their value from `code` (soft tissue only =
 * same skeleton, the paper's headline use). */
export function sampleCode(latents: readonly LatentInfo[], code: readonly number[], spread: number,
  group: LatentGroup, uniform: () => number, sampler: CodeSampler | null = null): number[] {
  if (!sampler) {
    return latents.map((latent, i) =>
      group === 'all' || latent.group === group
        ? latent.mean + spread * (latent.sigma || 1) * standardNormal(uniform)
        : code[i]);
  }
  const { indices, factor } = sampler[group];
  const n = indices.length;
  const normal = Array.from({ length: n }, () => standardNormal(uniform));
  const out = code.slice();
  for (let a = 0; a < n; a++) {
    let unit = 0;
    for (let b = 0; b <= a; b++) unit += factor[a * n + b] * normal[b];
    const latent = latents[indices[a]];
    out[indices[a]] = latent.mean + spread * (latent.sigma || 1) * unit;
  }
  return out;
}

/** Per measurement latent (by code index), the direction its slider moves the code along, in
 * code units per code unit of that latent: the input itself moves by that unit, the other
 * measurement inputs stay, only learned latents of its own layer move (a circumference keeps
 * the bones), and the decoded body outside its region changes as little as the model allows
 * (model.json's `measurement_edit_directions`, training/model/edit_directions.py). */
export type EditDirections = ReadonlyMap<number, Float64Array>;

/** The bundle's edit directions, checked (an Error says what is wrong); null without any. */
export function editDirections(latents: readonly LatentInfo[], directions: ModelInfo['measurement_edit_directions']): EditDirections | null {
  if (!directions) return null;
  const measurements = latents.filter((latent) => latent.kind === 'measurement');
  const out = new Map<number, Float64Array>();
  for (const latent of measurements) {
    const row = directions[latent.name];
    if (!Array.isArray(row) || row.length !== latents.length) {
      throw new Error(`measurement_edit_directions.${latent.name} is not a list of ${latents.length} numbers`);
    }
    const direction = Float64Array.from(row, Number);
    if (!direction.every(Number.isFinite)) throw new Error(`measurement_edit_directions.${latent.name} holds a non-finite entry`);
    for (const other of latents) {
      const expected = other.index === latent.index ? 1 : other.kind === 'measurement' || other.group !== latent.group ? 0 : null;
      if (expected !== null && direction[other.index] !== expected) {
        throw new Error(`measurement_edit_directions.${latent.name} moves ${other.name} by ${direction[other.index]} (expected ${expected})`);
      }
    }
    out.set(latent.index, direction);
  }
  return out;
}

/** The code with latent `index` set to `value` (code units), the rest moved along `direction`
 * by the same amount (null: that latent alone). */
export function editAlong(code: readonly number[], index: number, value: number, direction: Float64Array | null): number[] {
  const out = code.slice();
  const change = value - code[index];
  if (direction) for (let i = 0; i < out.length; i++) out[i] += direction[i] * change;
  out[index] = value;
  return out;
}
