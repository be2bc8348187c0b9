/** The figures of a registration: every scan point's distance to the registered surface (the
 * heatmap the page paints on the scan), its median and 90th percentile, and how much of the
 * template the scan covers. */
import type { ClosestPointKernel, ClosestPointSearch } from '../../geometry/closestPoint';

export interface ScanDistances {
  /** Per scan point, mm. */
  mm: Float32Array;
  medianMm: number;
  p90Mm: number;
}

/** The q-quantile (0–1) of sorted values (the nearest rank); NaN when empty. */
export function quantileOfSorted(sorted: Float32Array, q: number): number {
  if (sorted.length === 0) return NaN;
  return sorted[Math.min(sorted.length - 1, Math.round(q * (sorted.length - 1)))];
}

/** Each scan point's distance to the surface of `skin` with the template's faces. */
export async function scanToSurface(kernel: ClosestPointKernel, skin: Float32Array, faces: Uint32Array,
  scanPoints: Float32Array): Promise<ScanDistances> {
  const index = await kernel.buildTriangleIndex(skin, faces);
  const found = index.closestPointsOnSurface(scanPoints);
  const mm = new Float32Array(found.distanceSquared.length);
  for (let i = 0; i < mm.length; i++) mm[i] = 1000 * Math.sqrt(found.distanceSquared[i]);
  const sorted = mm.slice().sort();
  return { mm, medianMm: quantileOfSorted(sorted, 0.5), p90Mm: quantileOfSorted(sorted, 0.9) };
}

/** Share of the skin's vertices with a scan point (or the scan's surface) within `radiusM`. */
export function coverageOf(scan: ClosestPointSearch, skin: Float32Array, radiusM: number): number {
  const count = skin.length / 3;
  if (count === 0) return 0;
  let near = 0;
  if (scan.kind === 'triangles') {
    const found = scan.closestPointsOnSurface(skin, { maxDistance: radiusM });
    for (let v = 0; v < count; v++) if (found.triangle[v] >= 0) near++;
  } else {
    const found = scan.nearestPoints(skin, { maxDistance: radiusM });
    for (let v = 0; v < count; v++) if (found.index[v] >= 0) near++;
  }
  return near / count;
}
