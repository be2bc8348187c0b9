/** What tells head from feet and front from back on a standing body, measured on voxel
 * samples (so dense areas like the face count no more than the back):
 * - head versus feet: at the head end the last slab (the skull) is narrow next to the wide
 *   shoulder slab a little further in; at the feet end the last slab (two feet, toes forward)
 *   is as wide as or wider than the shins further in;
 * - front versus back: the feet reach forward of the shins (toes ~18 cm ahead of the ankle,
 *   the heel ~6 cm behind). */
import { dot3 } from './principalAxes';

export interface Slab {
  count: number;
  /** Mean of the samples' coordinates. */
  centre: Float64Array;
  /** Root-mean-square distance from the centre, across the axis. */
  spread: number;
}

/** Samples whose position along `axis`, as a fraction of [lo, hi], lies in [from, to]. */
export function slab(samples: Float64Array, axis: Float64Array, lo: number, hi: number, from: number, to: number): Slab {
  const centre = new Float64Array(3);
  const picked: number[] = [];
  for (let i = 0; i < samples.length; i += 3) {
    const t = (dot3(axis, samples.subarray(i, i + 3)) - lo) / (hi - lo);
    if (t < from || t > to) continue;
    picked.push(i);
    for (let k = 0; k < 3; k++) centre[k] += samples[i + k];
  }
  const count = picked.length;
  if (count === 0) return { count, centre, spread: 0 };
  for (let k = 0; k < 3; k++) centre[k] /= count;
  let sum = 0;
  for (const i of picked) {
    const d = [samples[i] - centre[0], samples[i + 1] - centre[1], samples[i + 2] - centre[2]];
    const along = dot3(d, axis);
    sum += d[0] ** 2 + d[1] ** 2 + d[2] ** 2 - along * along;
  }
  return { count, centre, spread: Math.sqrt(sum / count) };
}

export interface EndCue {
  /** +1 when the head is at the high end along the axis, −1 at the low end. */
  sign: 1 | -1;
  /** Feet end's narrowness ratio over the head end's: ≥ 1, larger is clearer. */
  ratio: number;
}

/** Narrowness of an end: the last 7 % against the slab 14–22 % in. */
function endNarrowness(samples: Float64Array, axis: Float64Array, lo: number, hi: number, highEnd: boolean): number {
  const range = (a: number, b: number): [number, number] => (highEnd ? [1 - b, 1 - a] : [a, b]);
  const tip = slab(samples, axis, lo, hi, ...range(0, 0.07));
  const inner = slab(samples, axis, lo, hi, ...range(0.14, 0.22));
  return tip.spread / Math.max(inner.spread, 1e-12);
}

export function headEnd(samples: Float64Array, axis: Float64Array, lo: number, hi: number): EndCue {
  const low = endNarrowness(samples, axis, lo, hi, false);
  const high = endNarrowness(samples, axis, lo, hi, true);
  return high <= low ? { sign: 1, ratio: low / Math.max(high, 1e-12) } : { sign: -1, ratio: high / Math.max(low, 1e-12) };
}

export interface FrontCue {
  /** +1 when the front is along +depthAxis. */
  sign: 1 | -1;
  /** How far the feet reach ahead of the shins, as a fraction of the height. */
  reach: number;
}

/** `lo`/`hi` along `up` (pointing to the head): the feet slab (0–5 %) against the shins and
 * knees (10–30 %), along the depth axis. */
export function frontSide(samples: Float64Array, up: Float64Array, lo: number, hi: number, depthAxis: Float64Array): FrontCue {
  const feet = slab(samples, up, lo, hi, 0, 0.05);
  const shins = slab(samples, up, lo, hi, 0.1, 0.3);
  const reach = (dot3(feet.centre, depthAxis) - dot3(shins.centre, depthAxis)) / (hi - lo);
  return { sign: reach >= 0 ? 1 : -1, reach: Math.abs(reach) };
}
