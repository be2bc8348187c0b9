/** Closest-point correspondences between the model's skin and a raw scan, in both directions,
 * with the pairs that would mislead a registration rejected: the step that iterative closest
 * point registration repeats (fit, pair again, fit).
 *
 * Model → scan: each model vertex paired with the closest point of the scan (on its surface
 * when it has faces, else its nearest point). Where the scan has a hole (soles, crown, armpits,
 * crotch) the closest point lies across the hole, far or facing another way: such pairs are
 * rejected by distance and by the angle between the two normals, so that the model fills the
 * hole instead of being pulled into it. Scan → model: each scan point paired with the closest
 * point on the model's surface (triangle and barycentric coordinates, so the pull spreads over
 * the triangle's corners). Stray points (a floor, a turntable, a second person's hand) lie far
 * from the model and are rejected by distance. A model vertex whose closest scan point lies on
 * a triangle at the edge of a hole is rejected too (Turk and Levoy's rule for zippered range
 * scans): near a hole's rim the closest point is the rim, whatever lies beyond it.
 *
 * Pure functions over typed arrays and a built ClosestPointSearch (either build). */
import type { ClosestPointSearch } from './closestPoint';

export interface RejectionRules {
  /** Pairs farther apart than this are dropped, metres. */
  maxDistanceM: number;
  /** Pairs whose normals differ by more than this are dropped, degrees (180: no angle test). */
  maxNormalAngleDeg: number;
  /** Whether the scan's normals point outward as the model's do. Raw scans often come with
   * their triangles wound either way, so by default a normal and its opposite count alike. */
  orientedScan?: boolean;
}

export interface RejectionCounts {
  kept: number;
  tooFar: number;
  badlyOriented: number;
  /** Model-to-scan pairs dropped because their scan point lies on a triangle at a hole's edge. */
  onBoundary: number;
}

/** 1 for each triangle with an edge that no other triangle shares (the rim of a hole or of the
 * scan), else 0. Each edge is filed under its lower vertex (a compressed row per vertex, a few
 * entries each), so counting an edge's triangles scans one short row: linear in the faces, where
 * a hash map of a 2M-triangle scan's 6M edges took seconds. */
export function boundaryTriangles(faces: Uint32Array): Uint8Array {
  let vertexCount = 0;
  for (let i = 0; i < faces.length; i++) if (faces[i] >= vertexCount) vertexCount = faces[i] + 1;
  const offsets = new Int32Array(vertexCount + 1);
  for (let f = 0; f < faces.length; f += 3) {
    for (let k = 0; k < 3; k++) offsets[Math.min(faces[f + k], faces[f + ((k + 1) % 3)]) + 1]++;
  }
  for (let v = 0; v < vertexCount; v++) offsets[v + 1] += offsets[v];
  const fill = offsets.slice(0, vertexCount);
  const higher = new Uint32Array(faces.length);
  for (let f = 0; f < faces.length; f += 3) {
    for (let k = 0; k < 3; k++) {
      const a = faces[f + k], b = faces[f + ((k + 1) % 3)];
      higher[fill[Math.min(a, b)]++] = Math.max(a, b);
    }
  }
  const out = new Uint8Array(faces.length / 3);
  for (let f = 0; f < faces.length; f += 3) {
    for (let k = 0; k < 3; k++) {
      const a = faces[f + k], b = faces[f + ((k + 1) % 3)];
      const low = Math.min(a, b), high = Math.max(a, b);
      let shared = 0;
      for (let i = offsets[low]; i < offsets[low + 1]; i++) if (higher[i] === high) shared++;
      if (shared === 1) {
        out[f / 3] = 1;
        break;
      }
    }
  }
  return out;
}

/** Model vertices and the scan points they are paired with. */
export interface ModelToScanPairs extends RejectionCounts {
  /** Model vertex of each kept pair. */
  vertex: Int32Array;
  /** Its scan point, 3 per pair, metres. */
  target: Float32Array;
}

/** Scan points and the model surface points they are paired with. */
export interface ScanToModelPairs extends RejectionCounts {
  /** Index into the scan points queried, per kept pair. */
  scanPoint: Int32Array;
  /** The model triangle and the barycentric coordinates of the closest point on it. */
  triangle: Int32Array;
  barycentric: Float32Array;
}

function cosineLimit(rules: RejectionRules): number {
  if (!(rules.maxDistanceM > 0)) throw new Error(`the largest pair distance must be positive, not ${rules.maxDistanceM} m`);
  if (!(rules.maxNormalAngleDeg >= 0 && rules.maxNormalAngleDeg <= 180)) {
    throw new Error(`the largest normal angle must lie in 0–180°, not ${rules.maxNormalAngleDeg}°`);
  }
  return Math.cos((rules.maxNormalAngleDeg * Math.PI) / 180);
}

/** Whether normals a (at i) and b (at j) agree within the rule (unknown normals always do). */
function agrees(a: Float32Array | null, i: number, b: Float32Array | null, j: number, limit: number, oriented: boolean): boolean {
  if (a === null || b === null || limit <= -1) return true;
  const dot = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1] + a[3 * i + 2] * b[3 * j + 2];
  const na = Math.hypot(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
  const nb = Math.hypot(b[3 * j], b[3 * j + 1], b[3 * j + 2]);
  if (na === 0 || nb === 0) return true;
  const cosine = dot / (na * nb);
  return (oriented ? cosine : Math.abs(cosine)) >= limit;
}

/** Pairs each model vertex (3V positions, 3V unit normals) with the scan: `scan` indexes the
 * scan's triangles or its points; for points, `scanPositions` are those points and
 * `scanNormals` their normals (null for a bare point cloud: no angle test). `scanBoundary`
 * (boundaryTriangles of the scan's faces) rejects pairs on a hole's rim. */
export function pairModelToScan(modelVertices: Float32Array, modelNormals: Float32Array, scan: ClosestPointSearch,
  scanPositions: Float32Array, scanNormals: Float32Array | null, rules: RejectionRules,
  scanBoundary: Uint8Array | null = null): ModelToScanPairs {
  const limit = cosineLimit(rules);
  const oriented = rules.orientedScan ?? false;
  const count = modelVertices.length / 3;
  const vertex = new Int32Array(count);
  const target = new Float32Array(3 * count);
  let kept = 0, tooFar = 0, badlyOriented = 0, onBoundary = 0;
  if (scan.kind === 'triangles') {
    const found = scan.closestPointsOnSurface(modelVertices, { maxDistance: rules.maxDistanceM });
    for (let v = 0; v < count; v++) {
      if (found.triangle[v] < 0) { tooFar++; continue; }
      if (scanBoundary?.[found.triangle[v]]) { onBoundary++; continue; }
      if (!agrees(modelNormals, v, found.normal, v, limit, oriented)) { badlyOriented++; continue; }
      vertex[kept] = v;
      target.set(found.point.subarray(3 * v, 3 * v + 3), 3 * kept);
      kept++;
    }
  } else {
    const found = scan.nearestPoints(modelVertices, { maxDistance: rules.maxDistanceM });
    for (let v = 0; v < count; v++) {
      const p = found.index[v];
      if (p < 0) { tooFar++; continue; }
      if (!agrees(modelNormals, v, scanNormals, p, limit, oriented)) { badlyOriented++; continue; }
      vertex[kept] = v;
      target.set(scanPositions.subarray(3 * p, 3 * p + 3), 3 * kept);
      kept++;
    }
  }
  return { vertex: vertex.slice(0, kept), target: target.slice(0, 3 * kept), kept, tooFar, badlyOriented, onBoundary };
}

/** Pairs each scan point (3P positions, 3P normals or null) with the closest point of the
 * model's surface, `model` being the index of the model's triangles and `modelNormals` its
 * vertex normals (the pair's normal is the barycentric blend of its triangle's corners). */
export function pairScanToModel(scanPoints: Float32Array, scanNormals: Float32Array | null, model: ClosestPointSearch,
  modelFaces: Uint32Array, modelNormals: Float32Array, rules: RejectionRules): ScanToModelPairs {
  if (model.kind !== 'triangles') throw new Error('the model side of scan-to-model pairs must be an index of its triangles');
  const limit = cosineLimit(rules);
  const oriented = rules.orientedScan ?? false;
  const count = scanPoints.length / 3;
  const found = model.closestPointsOnSurface(scanPoints, { maxDistance: rules.maxDistanceM });
  const scanPoint = new Int32Array(count);
  const triangle = new Int32Array(count);
  const barycentric = new Float32Array(3 * count);
  const blended = new Float32Array(3);
  let kept = 0, tooFar = 0, badlyOriented = 0;
  for (let s = 0; s < count; s++) {
    const t = found.triangle[s];
    if (t < 0) { tooFar++; continue; }
    blended.fill(0);
    for (let corner = 0; corner < 3; corner++) {
      const w = found.barycentric[3 * s + corner];
      const v = modelFaces[3 * t + corner];
      blended[0] += w * modelNormals[3 * v];
      blended[1] += w * modelNormals[3 * v + 1];
      blended[2] += w * modelNormals[3 * v + 2];
    }
    if (!agrees(scanNormals, s, blended, 0, limit, oriented)) { badlyOriented++; continue; }
    scanPoint[kept] = s;
    triangle[kept] = t;
    barycentric.set(found.barycentric.subarray(3 * s, 3 * s + 3), 3 * kept);
    kept++;
  }
  return { scanPoint: scanPoint.slice(0, kept), triangle: triangle.slice(0, kept), barycentric: barycentric.slice(0, 3 * kept),
    kept, tooFar, badlyOriented, onBoundary: 0 };
}
