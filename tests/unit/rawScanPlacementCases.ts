/** Raw-scan cases made from a registered body in the model's frame (public/examples/
 * female-a.obj: metres, z up, −y front): turned into other axes and units, turned about the
 * vertical, mirrored, with stray points and a floor patch added, or thinned to a point
 * cloud. Each case keeps the linear map and offset it applied, so a placement can be checked
 * against the truth. */
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { readRawScan } from '../../src/scan/raw/readRawScan';
import { axisRotation } from './scanFixtures';

export interface Body {
  positions: Float32Array;
  faces: Uint32Array;
}

/** One of the example scans (registered, model's frame), in metres. */
export function loadBody(file = 'female-a.obj', toMeters = 1): Body {
  const scan = readRawScan(file, readFileSync(resolve(__dirname, '../../public/examples', file)));
  if (!scan.faces) throw new Error(`${file} lists faces`);
  return { positions: scan.positions.map((v) => v * toMeters), faces: scan.faces };
}

export const multiply3 = (a: Float64Array, b: Float64Array): Float64Array =>
  Float64Array.from({ length: 9 }, (_, i) => {
    const r = Math.floor(i / 3), c = i % 3;
    return a[3 * r] * b[c] + a[3 * r + 1] * b[3 + c] + a[3 * r + 2] * b[6 + c];
  });

export const IDENTITY = Float64Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1]);
/** Model (z up, −y front) to a Y-up file facing +z: file = (x, z, −y). */
export const Y_UP = Float64Array.from([1, 0, 0, 0, 0, 1, 0, -1, 0]);
/** Upside down: z to −z (and y to −y, a proper turn). */
export const Z_DOWN = axisRotation(0, 180);
export const MIRROR_X = Float64Array.from([-1, 0, 0, 0, 1, 0, 0, 0, 1]);

export interface RawCase {
  name: string;
  positions: Float32Array;
  faces: Uint32Array | null;
  /** file = linear · model + offset, for the body's own vertices. */
  linear: Float64Array;
  offset: Float64Array;
  /** Which file vertex is body vertex i (−1 when dropped). */
  bodyIndex: Int32Array;
  mirrored: boolean;
  /** The body's vertices come first; then this many points of floor, turntable or fragment,
   * then the strays. */
  bodyPoints: number;
  strayPoints: number;
}

export interface CaseOptions {
  /** Model-frame turn, then axes change, applied as file = toMeters⁻¹ · axes · turn · model. */
  turnDegrees?: number;
  axes?: Float64Array;
  mirror?: boolean;
  unitsPerMeter?: number;
  offset?: [number, number, number];
  strays?: boolean;
  floor?: boolean;
  /** Keep this share of the vertices, without faces. */
  pointCloud?: number;
  /** Gaussian scanner noise on the body, metres (standard deviation). */
  noise?: number;
  /** Drop the triangles (and vertices) of the top of the head and of the soles, as scanners
   * that see neither leave holes there. */
  holes?: boolean;
  /** A round turntable of this diameter under the feet instead of the square mat, metres. */
  turntable?: number;
  /** A detached piece (a 6 cm blob of 300 points, like a scanned prop) 40 cm beside the body. */
  fragment?: boolean;
  /** An arbitrary extra rotation (about an oblique axis), degrees. */
  tilt?: { axis: [number, number, number]; degrees: number };
}

function rand(seed: number): () => number {
  let s = seed >>> 0;
  return () => ((s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 4294967296);
}

function axisAngle(axis: [number, number, number], degrees: number): Float64Array {
  const n = Math.hypot(...axis);
  const [x, y, z] = axis.map((v) => v / n);
  const c = Math.cos((degrees * Math.PI) / 180), s = Math.sin((degrees * Math.PI) / 180), t = 1 - c;
  return Float64Array.from([t * x * x + c, t * x * y - s * z, t * x * z + s * y, t * x * y + s * z, t * y * y + c, t * y * z - s * x,
    t * x * z - s * y, t * y * z + s * x, t * z * z + c]);
}

export function makeCase(name: string, body: Body, options: CaseOptions, seed = 1): RawCase {
  const random = rand(seed);
  const points: number[] = [];
  const faces: number[] = [];
  const n = body.positions.length / 3;
  const bodyIndex = new Int32Array(n).fill(-1);
  const cloud = options.pointCloud;
  let lo = Infinity, hi = -Infinity;
  for (let i = 2; i < body.positions.length; i += 3) {
    lo = Math.min(lo, body.positions[i]);
    hi = Math.max(hi, body.positions[i]);
  }
  const gauss = (): number => Math.sqrt(-2 * Math.log(1 - random())) * Math.cos(2 * Math.PI * random());
  const inHole = (i: number): boolean => options.holes === true &&
    (body.positions[3 * i + 2] > hi - 0.04 || body.positions[3 * i + 2] < lo + 0.012);
  for (let i = 0; i < n; i++) {
    if (cloud !== undefined && random() >= cloud) continue;
    if (inHole(i)) continue;
    bodyIndex[i] = points.length / 3;
    const sigma = options.noise ?? 0;
    points.push(body.positions[3 * i] + sigma * gauss(), body.positions[3 * i + 1] + sigma * gauss(), body.positions[3 * i + 2] + sigma * gauss());
  }
  if (cloud === undefined) {
    for (let f = 0; f < body.faces.length; f += 3) {
      const corners = [bodyIndex[body.faces[f]], bodyIndex[body.faces[f + 1]], bodyIndex[body.faces[f + 2]]];
      if (corners.every((c) => c >= 0)) faces.push(...corners);
    }
  }
  if (options.turntable !== undefined) {
    // A disc of points on rings 1.5 cm apart, 2 mm under the feet.
    const radius = options.turntable / 2;
    for (let r = 0; r <= radius; r += 0.015) {
      const around = Math.max(1, Math.round((2 * Math.PI * r) / 0.015));
      for (let k = 0; k < around; k++) {
        const a = (2 * Math.PI * k) / around;
        points.push(r * Math.cos(a), r * Math.sin(a), lo - 0.002 + 0.001 * (random() - 0.5));
      }
    }
  }
  if (options.fragment) {
    for (let k = 0; k < 300; k++) {
      const a = 2 * Math.PI * random(), b = Math.acos(2 * random() - 1);
      points.push(0.75 + 0.03 * Math.sin(b) * Math.cos(a), 0.1 + 0.03 * Math.sin(b) * Math.sin(a), 1.0 + 0.03 * Math.cos(b));
    }
  }
  if (options.floor) {
    // A 1.2 m square mat under the feet, a vertex every 1.5 cm, 1 mm of noise.
    const side = 81, first = points.length / 3;
    for (let a = 0; a < side; a++) for (let b = 0; b < side; b++) {
      points.push(-0.6 + (1.2 * a) / (side - 1), -0.6 + (1.2 * b) / (side - 1), lo - 0.002 + 0.001 * (random() - 0.5));
    }
    if (cloud === undefined) {
      for (let a = 0; a + 1 < side; a++) for (let b = 0; b + 1 < side; b++) {
        const v = first + a * side + b;
        faces.push(v, v + side, v + 1, v + 1, v + side, v + side + 1);
      }
    }
  }
  const bodyPoints = bodyIndex.filter((b) => b >= 0).length;
  let strayPoints = 0;
  if (options.strays) {
    const count = Math.round(0.01 * (points.length / 3));
    strayPoints = count;
    for (let k = 0; k < count; k++) points.push(-1.2 + 2.4 * random(), -1.2 + 2.4 * random(), lo - 0.3 + 2.5 * random());
  }
  let linear = axisRotation(2, options.turnDegrees ?? 0);
  if (options.mirror) linear = multiply3(linear, MIRROR_X);
  if (options.tilt) linear = multiply3(axisAngle(options.tilt.axis, options.tilt.degrees), linear);
  linear = multiply3(options.axes ?? IDENTITY, linear);
  linear = linear.map((v) => v * (options.unitsPerMeter ?? 1));
  const offset = Float64Array.from(options.offset ?? [0, 0, 0]);
  const out = new Float32Array(points.length);
  for (let i = 0; i < points.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      out[i + k] = linear[3 * k] * points[i] + linear[3 * k + 1] * points[i + 1] + linear[3 * k + 2] * points[i + 2] + offset[k];
    }
  }
  return { name, positions: out, faces: cloud === undefined ? Uint32Array.from(faces) : null, linear, offset, bodyIndex, mirrored: options.mirror ?? false, bodyPoints, strayPoints };
}

/** The body with every triangle split into four at its edges' midpoints, `times` over: a raw
 * scan's density (13,348 vertices become about 53k, 213k, 850k). */
export function subdivide(body: Body, times: number): Body {
  let positions = body.positions;
  let faces = body.faces;
  for (let t = 0; t < times; t++) {
    const points: number[] = Array.from(positions);
    const midpoints = new Map<number, number>();
    const n = positions.length / 3;
    const mid = (a: number, b: number): number => {
      const key = Math.min(a, b) * n + Math.max(a, b);
      let m = midpoints.get(key);
      if (m === undefined) {
        m = points.length / 3;
        for (let k = 0; k < 3; k++) points.push((points[3 * a + k] + points[3 * b + k]) / 2);
        midpoints.set(key, m);
      }
      return m;
    };
    const next = new Uint32Array(faces.length * 4);
    for (let f = 0; f < faces.length; f += 3) {
      const a = faces[f], b = faces[f + 1], c = faces[f + 2];
      const ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      next.set([a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca], 4 * f);
    }
    positions = Float32Array.from(points);
    faces = next;
  }
  return { positions, faces };
}
