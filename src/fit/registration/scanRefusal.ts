/** The rules by which registration refuses a scan: what is not a standing human body (a ball, a
 * chair, a box) and what is too little of one (a torso alone, only the legs). Two kinds of test:
 * the placed scan's proportions, cheap and decided before any fitting, and the fit's own figures
 * (how far the scan stays from the closest body the model makes, how much of the body the scan
 * covers), decided after it. Each refusal names the figure measured and the limit it missed. */
import { RegistrationRefused } from './registrationTypes';

/** Fewer points than this cannot show a body's shape (a scanner's coarsest mesh of a person has
 * some thousands). */
export const MIN_SCAN_POINTS = 500;

/** The tallest person standing is under 2.4 m; anything taller is something else (or placed in
 * the wrong units, which the placement would have said). */
export const MAX_BODY_HEIGHT_M = 2.4;

/** A standing person's smaller horizontal extent (front to back) against their height: about
 * 0.15 for a slim adult, 0.35 for a BMI of 55 with the feet ahead of the belly. A ball or a
 * cube is 1; 0.6 leaves room for any body and a forward stance. */
export const MAX_DEPTH_TO_HEIGHT = 0.6;

/** The wider horizontal extent against the height: arms straight out to the sides reach about
 * the height (the arm span); 1.3 leaves room for loose hair and a bent stance. */
export const MAX_WIDTH_TO_HEIGHT = 1.3;

/** The shortest full body the page takes: adolescents from about 12 years stand 1.4 m and
 * more; below 1.2 m a scan of a standing person lacks its head or its legs. */
export const MIN_STANDING_HEIGHT_M = 1.2;

/** After the model's fit, the median distance of the scan's points to its surface: a body the
 * model covers registers within a few millimetres; the benchmark's bodies at the ends the model
 * was not trained on (BMI 13–50, ages 14–80) come to 12–20 mm and are people all the same, who
 * must not be told they are not; a chair or a ball stays 40 mm and more off wherever the model
 * body is put. */
export const MAX_BODY_MEDIAN_MM = 25;

/** The same for a scan shorter than a standing person: a part registers less closely (nothing
 * holds its ends, and where along the body it lies is searched), a torso alone to about 20 mm;
 * a chair stays about 40 mm off, a ball 120 mm. */
export const MAX_PART_MEDIAN_MM = 30;

/** The share of the template's vertices that the scan must come near (coverage): a scan with
 * the usual holes (soles, crown, armpits, between the legs) covers 85–95 %; a torso without
 * head, arms and legs covers under 40 %. */
export const MIN_COVERAGE = 0.6;

/** Quantile-based extents: a few stray points must not decide. */
const LOW_QUANTILE = 0.005;
const HIGH_QUANTILE = 0.995;

export interface ScanProportions {
  points: number;
  /** Vertical extent, metres. */
  heightM: number;
  /** Horizontal extents along x and y, metres. */
  widthM: number;
  depthM: number;
}

function quantileSpan(values: Float32Array): number {
  if (values.length === 0) return 0;
  const sorted = values.slice().sort();
  const at = (q: number): number => sorted[Math.min(sorted.length - 1, Math.max(0, Math.round(q * (sorted.length - 1))))];
  return at(HIGH_QUANTILE) - at(LOW_QUANTILE);
}

/** The placed scan's extents (at most 50,000 of its points looked at, evenly spread). */
export function scanProportions(points: Float32Array): ScanProportions {
  const count = points.length / 3;
  const stride = Math.max(1, Math.floor(count / 50_000));
  const n = Math.floor((count + stride - 1) / stride);
  const xs = new Float32Array(n), ys = new Float32Array(n), zs = new Float32Array(n);
  for (let i = 0, k = 0; i < count && k < n; i += stride, k++) {
    xs[k] = points[3 * i]; ys[k] = points[3 * i + 1]; zs[k] = points[3 * i + 2];
  }
  const x = quantileSpan(xs), y = quantileSpan(ys);
  return { points: count, heightM: quantileSpan(zs), widthM: Math.max(x, y), depthM: Math.min(x, y) };
}

const metres = (value: number): string => `${value.toFixed(2)} m`;

/** Refuses, before any fitting, a scan whose proportions no standing person has. A scan shorter
 * than a standing person may be a part of one, whose proportions are a part's (a torso with its
 * arms is as deep as it is tall): the fit decides for it. */
export function refuseByProportions(p: ScanProportions): void {
  if (p.points < MIN_SCAN_POINTS) {
    throw new RegistrationRefused('too-partial', `The scan has only ${p.points} points; a body needs at least ${MIN_SCAN_POINTS}.`,
      { measure: 'points', value: p.points, limit: MIN_SCAN_POINTS, unit: 'count' });
  }
  if (p.heightM > MAX_BODY_HEIGHT_M) {
    throw new RegistrationRefused('not-a-body', `The scan stands ${metres(p.heightM)} tall; no person is taller than ${metres(MAX_BODY_HEIGHT_M)}.`,
      { measure: 'height', value: p.heightM, limit: MAX_BODY_HEIGHT_M, unit: 'm' });
  }
  if (p.heightM < MIN_STANDING_HEIGHT_M) return;
  if (p.depthM > MAX_DEPTH_TO_HEIGHT * p.heightM) {
    throw new RegistrationRefused('not-a-body', `The scan is ${metres(p.depthM)} deep and ${metres(p.heightM)} tall `
      + `(${(p.depthM / p.heightM).toFixed(2)} of its height); a standing person is at most ${MAX_DEPTH_TO_HEIGHT} of their height deep.`,
      { measure: 'depth-to-height', value: p.depthM / p.heightM, limit: MAX_DEPTH_TO_HEIGHT, unit: 'ratio' });
  }
  if (p.widthM > MAX_WIDTH_TO_HEIGHT * p.heightM) {
    throw new RegistrationRefused('not-a-body', `The scan is ${metres(p.widthM)} wide and ${metres(p.heightM)} tall `
      + `(${(p.widthM / p.heightM).toFixed(2)} of its height); a standing person is at most ${MAX_WIDTH_TO_HEIGHT} of their height wide.`,
      { measure: 'width-to-height', value: p.widthM / p.heightM, limit: MAX_WIDTH_TO_HEIGHT, unit: 'ratio' });
  }
}

/** Refuses, after the fit, a scan the model body does not explain, or that covers too little of it. */
export function refuseByFit(p: ScanProportions, scanToModelMedianMm: number, coverage: number): void {
  const limit = p.heightM < MIN_STANDING_HEIGHT_M ? MAX_PART_MEDIAN_MM : MAX_BODY_MEDIAN_MM;
  if (!(scanToModelMedianMm <= limit)) {
    throw new RegistrationRefused('not-a-body', `The scan stays a median ${scanToModelMedianMm.toFixed(1)} mm from the closest body `
      + `the model makes; a body's scan comes within ${limit} mm.`,
      { measure: 'median-distance', value: scanToModelMedianMm, limit, unit: 'mm' });
  }
  if (p.heightM < MIN_STANDING_HEIGHT_M) {
    throw new RegistrationRefused('too-partial', `The scan is only ${metres(p.heightM)} tall; a whole standing body is at least `
      + `${metres(MIN_STANDING_HEIGHT_M)} from head to feet.`,
      { measure: 'height', value: p.heightM, limit: MIN_STANDING_HEIGHT_M, unit: 'm' });
  }
  if (coverage < MIN_COVERAGE) {
    throw new RegistrationRefused('too-partial', `The scan covers ${(100 * coverage).toFixed(0)} % of the body; at least `
      + `${(100 * MIN_COVERAGE).toFixed(0)} % is needed.`,
      { measure: 'coverage', value: coverage, limit: MIN_COVERAGE, unit: 'share' });
  }
}
