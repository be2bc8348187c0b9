/** The arithmetic of a hand-drawn plot: linear maps from data to SVG units and tick values on
 * round numbers (1, 2 or 5 × 10ⁿ), so axes read without a charting library. */

export type Extent = readonly [number, number];

/** A linear map from `domain` onto `range`; a domain of zero width maps to the range's middle. */
export function linearScale(domain: Extent, range: Extent): (value: number) => number {
  const [d0, d1] = domain;
  const [r0, r1] = range;
  if (d1 === d0) return () => (r0 + r1) / 2;
  const k = (r1 - r0) / (d1 - d0);
  return (value) => r0 + (value - d0) * k;
}

/** The smallest interval holding every finite value given, or null for none. */
export function extentOf(values: Iterable<number>): [number, number] | null {
  let low = Infinity;
  let high = -Infinity;
  for (const v of values) {
    if (!Number.isFinite(v)) continue;
    low = Math.min(low, v);
    high = Math.max(high, v);
  }
  return low <= high ? [low, high] : null;
}

/** `extent` widened by `share` of its width on each side; a single point gets ± `minHalfWidth`. */
export function padded(extent: Extent, share: number, minHalfWidth: number): [number, number] {
  const [low, high] = extent;
  const pad = high > low ? (high - low) * share : minHalfWidth;
  return [low - pad, high + pad];
}

/** The round step that gives about `count` intervals over `width`. */
export function tickStep(width: number, count: number): number {
  const raw = width / Math.max(1, count);
  const power = Math.pow(10, Math.floor(Math.log10(raw)));
  const mantissa = raw / power;
  const nice = mantissa < 1.5 ? 1 : mantissa < 3.5 ? 2 : mantissa < 7.5 ? 5 : 10;
  return nice * power;
}

/** Round tick values inside [low, high], about `count` intervals apart. */
export function niceTicks(low: number, high: number, count = 5): number[] {
  if (!(Number.isFinite(low) && Number.isFinite(high)) || high <= low) return Number.isFinite(low) ? [low] : [];
  const step = tickStep(high - low, count);
  const ticks: number[] = [];
  for (let k = Math.ceil(low / step - 1e-9); k * step <= high + step * 1e-9; k++) {
    // k × step, not repeated addition: 0.1 + 0.2 must stay 0.3 on the axis.
    ticks.push(Number((k * step).toPrecision(12)));
  }
  return ticks;
}
