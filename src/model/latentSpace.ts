/** Latent code arithmetic: slider units (sigma, centimeters) to code units and back. A
 * measurement latent's code is (value_m - mean_m) / std_m (the model's measurement injection);
 * every latent's sigma slider is (code - mean) / sigma over the training codes. */
import type { LatentInfo } from './bundleTypes';
import { centimeters, sigmas, type Centimeters, type Sigmas } from '../geometry/units';

export const toSigma = (latent: LatentInfo, code: number): Sigmas =>
  sigmas((code - latent.mean) / (latent.sigma || 1));

export const fromSigma = (latent: LatentInfo, value: Sigmas): number =>
  latent.mean + value * (latent.sigma || 1);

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

/** A random body at `spread` sigmas: each latent of the group is drawn from
 * N(mean, (spread * sigma)^2); latents outside the group keep their value from `code`
 * (soft tissue only = same skeleton, the paper's headline use). */
export function sampleCode(latents: readonly LatentInfo[], code: readonly number[], spread: number,
  group: LatentGroup, uniform: () => number): number[] {
  return latents.map((latent, i) =>
    group === 'all' || latent.group === group
      ? latent.mean + spread * (latent.sigma || 1) * standardNormal(uniform)
      : code[i]);
}
