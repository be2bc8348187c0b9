/** The floor or turntable a scan stood on: a large flat patch at one end of the body, with
 * (nearly) the whole body on one side of it. Found by RANSAC over the voxel samples, each
 * trial plane drawn from three samples close together (a floor patch is local, so triples
 * from one neighbourhood hit it far more often than triples from anywhere), then refined by
 * a least-squares fit to its inliers. */
import { cross3, dot3, normalize3, principalAxes } from './principalAxes';

export interface FloorPlane {
  /** Unit normal, pointing from the floor toward the body. */
  normal: Float64Array;
  /** normal · p on the plane. */
  offset: number;
  /** Samples within the tolerance of the plane. */
  inliers: number;
  /** Their area, in the scan's units squared (samples × voxel area). */
  area: number;
}

function random(seed: number): () => number {
  let s = seed >>> 0;
  return () => {
    s = (Math.imul(s, 1664525) + 1013904223) >>> 0;
    return s / 4294967296;
  };
}

interface Candidate {
  normal: Float64Array;
  offset: number;
}

function countSides(samples: Float64Array, plane: Candidate, tolerance: number): { inliers: number; above: number; below: number } {
  let inliers = 0, above = 0, below = 0;
  const n = plane.normal;
  for (let i = 0; i < samples.length; i += 3) {
    const d = n[0] * samples[i] + n[1] * samples[i + 1] + n[2] * samples[i + 2] - plane.offset;
    if (d > tolerance) above++;
    else if (d < -tolerance) below++;
    else inliers++;
  }
  return { inliers, above, below };
}

function refine(samples: Float64Array, plane: Candidate, tolerance: number): Candidate {
  const indices: number[] = [];
  for (let i = 0; i < samples.length / 3; i++) {
    const d = dot3(plane.normal, samples.subarray(3 * i, 3 * i + 3)) - plane.offset;
    if (Math.abs(d) <= tolerance) indices.push(i);
  }
  if (indices.length < 3) return plane;
  const fit = principalAxes(samples, indices);
  let normal = fit.axes[2];
  if (dot3(normal, plane.normal) < 0) normal = normal.map((v) => -v);
  return { normal, offset: dot3(normal, fit.centre) };
}

/** `voxelSize` is the spacing of the samples; `minimumArea` the smallest patch taken for a
 * floor (larger than two soles); `longAxis` the body's long axis, which a floor's normal must
 * follow within 35° (a plane along the back is flat-ish too, but lies along the body). */
export function findFloor(samples: Float64Array, voxelSize: number, minimumArea: number, longAxis: Float64Array, neighbourhood: number): FloorPlane | null {
  const count = samples.length / 3;
  if (count < 50) return null;
  const tolerance = 0.6 * voxelSize;
  // Samples by coarse cell, to draw triples from one neighbourhood.
  const cells = new Map<string, number[]>();
  const cellOf: string[] = [];
  for (let i = 0; i < count; i++) {
    const k = `${Math.floor(samples[3 * i] / neighbourhood)},${Math.floor(samples[3 * i + 1] / neighbourhood)},${Math.floor(samples[3 * i + 2] / neighbourhood)}`;
    cellOf.push(k);
    const list = cells.get(k);
    if (list) list.push(i);
    else cells.set(k, [i]);
  }
  const rand = random(12345);
  let best: { plane: Candidate; score: number } | null = null;
  for (let trial = 0; trial < 400; trial++) {
    const i = Math.floor(rand() * count);
    const near = cells.get(cellOf[i]) ?? [];
    if (near.length < 3) continue;
    const j = near[Math.floor(rand() * near.length)], k = near[Math.floor(rand() * near.length)];
    if (j === i || k === i || j === k) continue;
    const a = samples.subarray(3 * i, 3 * i + 3), b = samples.subarray(3 * j, 3 * j + 3), c = samples.subarray(3 * k, 3 * k + 3);
    const raw = cross3([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
    if (Math.hypot(raw[0], raw[1], raw[2]) < 1e-12) continue;
    const normal = normalize3(raw);
    if (Math.abs(dot3(normal, longAxis)) < Math.cos((35 * Math.PI) / 180)) continue;
    const plane = { normal, offset: dot3(normal, a) };
    const sides = countSides(samples, plane, tolerance);
    if (best === null || sides.inliers > best.score) best = { plane, score: sides.inliers };
  }
  if (!best) return null;
  let plane = best.plane;
  for (let round = 0; round < 3; round++) plane = refine(samples, plane, tolerance);
  const sides = countSides(samples, plane, tolerance);
  const area = sides.inliers * voxelSize * voxelSize;
  if (area < minimumArea) return null;
  // The body stands on one side: at most 3 % of the other samples on the far side.
  const off = Math.min(sides.above, sides.below);
  if (off > 0.03 * (sides.above + sides.below)) return null;
  if (sides.below > sides.above) plane = { normal: plane.normal.map((v) => -v), offset: -plane.offset };
  return { normal: plane.normal, offset: plane.offset, inliers: sides.inliers, area };
}
