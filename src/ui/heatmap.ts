/** The displacement heatmap of Fig. 11: millimeters to colours on a perceptually ordered ramp
 * (dark blue → teal → yellow → red), with the legend's stops. Colours are linear RGB, as
 * three.js vertex colours expect. */

const RAMP: readonly [number, number, number][] = [
  [0.02, 0.05, 0.35], [0.0, 0.45, 0.55], [0.55, 0.8, 0.25], [1.0, 0.85, 0.1], [0.85, 0.1, 0.05],
];

export function rampColor(t: number): [number, number, number] {
  const x = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  const f = x - i;
  const a = RAMP[i], b = RAMP[i + 1];
  return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
}

/** A legend maximum that is a round number of millimeters, at least 1. */
export function legendMaxMm(values: Float32Array): number {
  let max = 0;
  for (let i = 0; i < values.length; i++) if (values[i] > max) max = values[i];
  const steps = [1, 2, 5, 10, 20, 30, 50, 75, 100, 150, 200];
  return steps.find((s) => s >= max) ?? Math.ceil(max / 50) * 50;
}

export function heatmapColors(displacementMm: Float32Array, maxMm: number, out = new Float32Array(3 * displacementMm.length)): Float32Array {
  for (let v = 0; v < displacementMm.length; v++) {
    const [r, g, b] = rampColor(displacementMm[v] / maxMm);
    out[3 * v] = r; out[3 * v + 1] = g; out[3 * v + 2] = b;
  }
  return out;
}

/** CSS gradient of the ramp for the legend bar. */
export function rampCss(): string {
  const toSrgb = (c: number): number => Math.round(255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055));
  const stops = RAMP.map((c, i) => `rgb(${c.map(toSrgb).join(',')}) ${(100 * i) / (RAMP.length - 1)}%`);
  return `linear-gradient(to right, ${stops.join(', ')})`;
}
