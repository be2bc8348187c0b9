/** The high-resolution bones in a decoded wrap: the RBF warp of Section 5.3 (rbf.ts), then
 * what the warp misses at the wrap itself. The warp interpolates only at its centers, which lie
 * outside region E, so inside E (skull, hands, feet, where the wrap is the skin plus the
 * template's offset) it extrapolates from the neck, wrists and ankles: on the mean body finger
 * bones stood up to 13 mm out of the skin, and under a fitted scan's own head the skull up to
 * 40 mm. So the wrap's own template vertices go through the warp too, and each bone vertex
 * moves by the residual r_j = wrap_j − warp(template wrap_j) of its K nearest template-wrap
 * vertices, weighted w_j = (1 − d_j / d_{K+1})² (normalized; continuous as neighbours change):
 * the bones then follow the wrap everywhere, E included, where the warp alone follows it only
 * at the centers. Both workers take the residual at the wrap shown (a model body's, a person's).
 * Outside E that wrap depends on the skeleton alone; inside E it is the skin at the template
 * offset, so the skull, hand and foot bones follow the skin (holding them at the mean soft
 * tissue's wrap instead left thousands of them outside the skin of soft-tissue samples, whose
 * heads and hands the decoder moves by centimetres). */
import { REFERENCE_POINT_WARP, warpPoints, type PointWarpKernel, type RbfSystem } from './rbf';

export const RESIDUAL_NEIGHBOURS = 8;

/** Per bone vertex, its K nearest template-wrap vertices and their weights (template pose). */
export interface WrapResidualWeights {
  neighbours: number;
  /** P·K wrap vertex ids and weights (each bone's K sum to 1). */
  ids: Int32Array;
  weights: Float32Array;
}

/** The weights of `bones` (flat 3P, template pose) among `templateWrap` (flat 3V): a uniform
 * grid over the wrap, searched ring by ring until the K + 1 nearest are certain (3 cm cells:
 * 64,168 bones among 13,348 wrap vertices in about 0.12 s, against 0.35–0.43 s with 1 cm). */
export function wrapResidualWeights(templateWrap: Float32Array, bones: Float32Array,
  neighbours = RESIDUAL_NEIGHBOURS, cellSize = 0.03): WrapResidualWeights {
  const v = templateWrap.length / 3, p = bones.length / 3, k = neighbours;
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < v; i++) for (let a = 0; a < 3; a++) {
    lo[a] = Math.min(lo[a], templateWrap[3 * i + a]);
    hi[a] = Math.max(hi[a], templateWrap[3 * i + a]);
  }
  const dims = lo.map((l, a) => Math.max(1, Math.ceil((hi[a] - l) / cellSize) + 1));
  const cellOf = (x: number, a: number): number => Math.min(dims[a] - 1, Math.max(0, Math.floor((x - lo[a]) / cellSize)));
  const cellStart = new Int32Array(dims[0] * dims[1] * dims[2] + 1);
  const cell = new Int32Array(v);
  for (let i = 0; i < v; i++) {
    cell[i] = (cellOf(templateWrap[3 * i + 2], 2) * dims[1] + cellOf(templateWrap[3 * i + 1], 1)) * dims[0] + cellOf(templateWrap[3 * i], 0);
    cellStart[cell[i] + 1]++;
  }
  for (let c = 0; c + 1 < cellStart.length; c++) cellStart[c + 1] += cellStart[c];
  const fill = cellStart.slice(0, -1);
  const cellVertices = new Int32Array(v);
  for (let i = 0; i < v; i++) cellVertices[fill[cell[i]]++] = i;

  const ids = new Int32Array(p * k), weights = new Float32Array(p * k);
  const bestId = new Int32Array(k + 1), bestD2 = new Float64Array(k + 1);
  for (let b = 0; b < p; b++) {
    const x = bones[3 * b], y = bones[3 * b + 1], z = bones[3 * b + 2];
    const cx = cellOf(x, 0), cy = cellOf(y, 1), cz = cellOf(z, 2);
    bestD2.fill(Infinity);
    bestId.fill(-1);
    for (let ring = 0; ; ring++) {
      // Every point outside the rings searched so far is at least (ring − 1)·cellSize away.
      const reach = Math.max(0, ring - 1) * cellSize;
      if (bestD2[k] < reach * reach) break;
      if (ring > Math.max(dims[0], dims[1], dims[2])) break;
      for (let iz = cz - ring; iz <= cz + ring; iz++) {
        if (iz < 0 || iz >= dims[2]) continue;
        for (let iy = cy - ring; iy <= cy + ring; iy++) {
          if (iy < 0 || iy >= dims[1]) continue;
          for (let ix = cx - ring; ix <= cx + ring; ix++) {
            if (ix < 0 || ix >= dims[0]) continue;
            if (Math.max(Math.abs(ix - cx), Math.abs(iy - cy), Math.abs(iz - cz)) !== ring) continue;
            const c = (iz * dims[1] + iy) * dims[0] + ix;
            for (let e = cellStart[c]; e < cellStart[c + 1]; e++) {
              const i = cellVertices[e];
              const dx = templateWrap[3 * i] - x, dy = templateWrap[3 * i + 1] - y, dz = templateWrap[3 * i + 2] - z;
              const d2 = dx * dx + dy * dy + dz * dz;
              if (d2 >= bestD2[k]) continue;
              let slot = k; // insertion into the sorted K + 1 nearest
              while (slot > 0 && bestD2[slot - 1] > d2) {
                bestD2[slot] = bestD2[slot - 1];
                bestId[slot] = bestId[slot - 1];
                slot--;
              }
              bestD2[slot] = d2;
              bestId[slot] = i;
            }
          }
        }
      }
    }
    const limit = Math.sqrt(bestD2[k]);
    let sum = 0;
    for (let j = 0; j < k; j++) {
      const w = Number.isFinite(limit) && limit > 0 ? (1 - Math.sqrt(bestD2[j]) / limit) ** 2 : j === 0 ? 1 : 0;
      ids[b * k + j] = Math.max(0, bestId[j]);
      weights[b * k + j] = w;
      sum += w;
    }
    for (let j = 0; j < k; j++) weights[b * k + j] = sum > 0 ? weights[b * k + j] / sum : j === 0 ? 1 : 0;
  }
  return { neighbours: k, ids, weights };
}

/** Bones (flat 3P, template pose) carried into `wrap` (flat 3V): the warp with `coefficients`
 * (rbfCoefficients of this wrap), then `addWrapResidual`, both evaluated by `kernel`. Writes
 * and returns `out`. */
export function embedBones(system: RbfSystem, coefficients: Float64Array, wrap: Float32Array, bones: Float32Array,
  residual: WrapResidualWeights | null, out: Float32Array = new Float32Array(bones.length),
  kernel: PointWarpKernel = REFERENCE_POINT_WARP): Float32Array {
  warpPoints(system, coefficients, bones, out, kernel);
  return addWrapResidual(system, coefficients, wrap, residual, out, kernel);
}

/** Moves bones already warped into `wrap` (`warped`, flat 3P, in place) by the interpolated
 * residual of the warp at the wrap's own vertices; a no-op without weights or without the
 * template wrap in the bundle. */
export function addWrapResidual(system: RbfSystem, coefficients: Float64Array, wrap: Float32Array,
  residual: WrapResidualWeights | null, warped: Float32Array, kernel: PointWarpKernel = REFERENCE_POINT_WARP): Float32Array {
  if (!residual || !system.templateWrap) return warped;
  const missed = warpPoints(system, coefficients, system.templateWrap, undefined, kernel);
  for (let i = 0; i < missed.length; i++) missed[i] = wrap[i] - missed[i];
  const { neighbours: k, ids, weights } = residual;
  for (let b = 0; b < warped.length / 3; b++) {
    let dx = 0, dy = 0, dz = 0;
    for (let j = b * k; j < (b + 1) * k; j++) {
      const i = 3 * ids[j], w = weights[j];
      dx += w * missed[i]; dy += w * missed[i + 1]; dz += w * missed[i + 2];
    }
    warped[3 * b] += dx; warped[3 * b + 1] += dy; warped[3 * b + 2] += dz;
  }
  return warped;
}

/** 1 for each bone vertex with a neighbour (of nonzero weight) in `regionMask` (per wrap
 * vertex): the bones that move with region E's skin rather than with the skeleton alone. */
export function bonesFollowingRegion(residual: WrapResidualWeights, regionMask: Uint8Array): Uint8Array {
  const { neighbours: k, ids, weights } = residual;
  const out = new Uint8Array(ids.length / k);
  for (let b = 0; b < out.length; b++) {
    for (let j = b * k; j < (b + 1) * k; j++) if (weights[j] > 0 && regionMask[ids[j]]) out[b] = 1;
  }
  return out;
}
