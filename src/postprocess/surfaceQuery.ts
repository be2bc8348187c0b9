/** Signed depth of points below a triangle surface (Section 5.2's collision test), with a
 * uniform grid over the triangles. The sign comes from the area-weighted vertex normals
 * interpolated at the closest point (a Phong pseudonormal), which is robust on smooth body
 * meshes and needs no edge tables. Written with flat typed arrays and plain loops so that the
 * AssemblyScript port (src/wasm/assembly/pushOut.ts) is a line-by-line copy. */

export interface SurfaceGrid {
  positions: Float32Array;
  faces: Uint32Array;
  /** Area-weighted unit vertex normals (3V). */
  normals: Float64Array;
  /** Per triangle: a, b − a, c − a, (b−a)·(b−a), (b−a)·(c−a), (c−a)·(c−a), unit normal (15). */
  triangles: Float64Array;
  origin: Float64Array;
  cellSize: number;
  dims: Int32Array;
  /** Triangles of cell c: cellTriangles[cellStart[c] .. cellStart[c+1]). */
  cellStart: Int32Array;
  cellTriangles: Int32Array;
  /** Per-triangle stamp, so a triangle in several cells is tested once per query. */
  stamp: Int32Array;
  query: number;
}

export interface SurfacePoint {
  found: boolean;
  /** Closest point on the surface and the outward unit normal there. */
  point: Float64Array;
  normal: Float64Array;
  distance: number;
  /** The triangle the closest point lies on (when found). */
  triangle?: number;
}

const TRIANGLE_STRIDE = 15;

export function vertexNormals(positions: Float32Array, faces: Uint32Array): Float64Array {
  const normals = new Float64Array(positions.length);
  for (let f = 0; f < faces.length; f += 3) {
    const a = 3 * faces[f], b = 3 * faces[f + 1], c = 3 * faces[f + 2];
    const ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
    const vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    for (const v of [a, b, c]) {
      normals[v] += nx; normals[v + 1] += ny; normals[v + 2] += nz;
    }
  }
  for (let v = 0; v < normals.length; v += 3) {
    const length = Math.sqrt(normals[v] * normals[v] + normals[v + 1] * normals[v + 1] + normals[v + 2] * normals[v + 2]);
    if (length > 0) {
      normals[v] /= length; normals[v + 1] /= length; normals[v + 2] /= length;
    }
  }
  return normals;
}

/** Cells of `cellSize` over the surface's bounding box grown by `margin`; at most 2^21 cells. */
export function buildSurfaceGrid(positions: Float32Array, faces: Uint32Array, cellSize: number, margin: number): SurfaceGrid {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    for (let a = 0; a < 3; a++) {
      if (positions[i + a] < lo[a]) lo[a] = positions[i + a];
      if (positions[i + a] > hi[a]) hi[a] = positions[i + a];
    }
  }
  const origin = Float64Array.from([lo[0] - margin, lo[1] - margin, lo[2] - margin]);
  let size = cellSize;
  const dims = new Int32Array(3);
  for (;;) {
    for (let a = 0; a < 3; a++) dims[a] = Math.max(1, Math.ceil((hi[a] + margin - origin[a]) / size));
    if (dims[0] * dims[1] * dims[2] <= 1 << 21) break;
    size *= 1.5;
  }
  const cellCount = dims[0] * dims[1] * dims[2];
  const cellStart = new Int32Array(cellCount + 1);
  const triangleCount = faces.length / 3;
  const range = new Int32Array(6 * triangleCount);
  for (let t = 0; t < triangleCount; t++) {
    for (let a = 0; a < 3; a++) {
      const p = positions[3 * faces[3 * t] + a], q = positions[3 * faces[3 * t + 1] + a], r = positions[3 * faces[3 * t + 2] + a];
      const min = Math.min(p, q, r), max = Math.max(p, q, r);
      range[6 * t + a] = Math.min(dims[a] - 1, Math.max(0, Math.floor((min - origin[a]) / size)));
      range[6 * t + 3 + a] = Math.min(dims[a] - 1, Math.max(0, Math.floor((max - origin[a]) / size)));
    }
    for (let z = range[6 * t + 2]; z <= range[6 * t + 5]; z++)
      for (let y = range[6 * t + 1]; y <= range[6 * t + 4]; y++)
        for (let x = range[6 * t]; x <= range[6 * t + 3]; x++) cellStart[(z * dims[1] + y) * dims[0] + x + 1]++;
  }
  for (let c = 0; c < cellCount; c++) cellStart[c + 1] += cellStart[c];
  const fill = cellStart.slice(0, cellCount);
  const cellTriangles = new Int32Array(cellStart[cellCount]);
  for (let t = 0; t < triangleCount; t++) {
    for (let z = range[6 * t + 2]; z <= range[6 * t + 5]; z++)
      for (let y = range[6 * t + 1]; y <= range[6 * t + 4]; y++)
        for (let x = range[6 * t]; x <= range[6 * t + 3]; x++) cellTriangles[fill[(z * dims[1] + y) * dims[0] + x]++] = t;
  }
  const triangles = new Float64Array(TRIANGLE_STRIDE * triangleCount);
  for (let t = 0; t < triangleCount; t++) {
    const a = 3 * faces[3 * t], b = 3 * faces[3 * t + 1], c = 3 * faces[3 * t + 2];
    const ax = positions[a], ay = positions[a + 1], az = positions[a + 2];
    const abx = positions[b] - ax, aby = positions[b + 1] - ay, abz = positions[b + 2] - az;
    const acx = positions[c] - ax, acy = positions[c + 1] - ay, acz = positions[c + 2] - az;
    const o = TRIANGLE_STRIDE * t;
    triangles[o] = ax; triangles[o + 1] = ay; triangles[o + 2] = az;
    triangles[o + 3] = abx; triangles[o + 4] = aby; triangles[o + 5] = abz;
    triangles[o + 6] = acx; triangles[o + 7] = acy; triangles[o + 8] = acz;
    triangles[o + 9] = abx * abx + aby * aby + abz * abz;
    triangles[o + 10] = abx * acx + aby * acy + abz * acz;
    triangles[o + 11] = acx * acx + acy * acy + acz * acz;
    const nx = aby * acz - abz * acy, ny = abz * acx - abx * acz, nz = abx * acy - aby * acx;
    const length = Math.sqrt(nx * nx + ny * ny + nz * nz);
    const inv = length > 0 ? 1 / length : 0;
    triangles[o + 12] = nx * inv; triangles[o + 13] = ny * inv; triangles[o + 14] = nz * inv;
  }
  return { positions, faces, normals: vertexNormals(positions, faces), triangles, origin, cellSize: size, dims, cellStart,
    cellTriangles, stamp: new Int32Array(triangleCount).fill(-1), query: 0 };
}

/** Closest point on triangle t to p (Ericson, Real-Time Collision Detection 5.1.5, with the
 * edge dot products precomputed); writes the barycentric weights of a, b, c into `weights`
 * (weights[3] = 1 when the closest point is inside the face, 0 on an edge or corner) and
 * returns the squared distance. */
export function closestOnTriangle(px: number, py: number, pz: number, triangles: Float64Array, t: number,
  weights: Float64Array): number {
  const o = TRIANGLE_STRIDE * t;
  const apx = px - triangles[o], apy = py - triangles[o + 1], apz = pz - triangles[o + 2];
  const abx = triangles[o + 3], aby = triangles[o + 4], abz = triangles[o + 5];
  const acx = triangles[o + 6], acy = triangles[o + 7], acz = triangles[o + 8];
  const d1 = abx * apx + aby * apy + abz * apz;
  const d2 = acx * apx + acy * apy + acz * apz;
  let u: number, v: number, w: number, inside = 0;
  if (d1 <= 0 && d2 <= 0) {
    u = 1; v = 0; w = 0;
  } else {
    const d3 = d1 - triangles[o + 9];
    const d4 = d2 - triangles[o + 10];
    const d5 = d1 - triangles[o + 10];
    const d6 = d2 - triangles[o + 11];
    const vc = d1 * d4 - d3 * d2;
    const vb = d5 * d2 - d1 * d6;
    const va = d3 * d6 - d5 * d4;
    if (d3 >= 0 && d4 <= d3) {
      u = 0; v = 1; w = 0;
    } else if (d6 >= 0 && d5 <= d6) {
      u = 0; v = 0; w = 1;
    } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      const k = d1 / (d1 - d3);
      u = 1 - k; v = k; w = 0;
    } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
      const k = d2 / (d2 - d6);
      u = 1 - k; v = 0; w = k;
    } else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
      const k = (d4 - d3) / (d4 - d3 + (d5 - d6));
      u = 0; v = 1 - k; w = k;
    } else {
      const denominator = 1 / (va + vb + vc);
      v = vb * denominator;
      w = vc * denominator;
      u = 1 - v - w;
      inside = 1;
    }
  }
  weights[0] = u; weights[1] = v; weights[2] = w; weights[3] = inside;
  const qx = v * abx + w * acx - apx, qy = v * aby + w * acy - apy, qz = v * abz + w * acz - apz;
  return qx * qx + qy * qy + qz * qz;
}

/** The closest surface point to p within `radius` (else found = false) and the normal there. */
export function closestSurfacePoint(grid: SurfaceGrid, px: number, py: number, pz: number, radius: number,
  out: SurfacePoint, weights = new Float64Array(4)): SurfacePoint {
  const { positions, faces, origin, cellSize, dims } = grid;
  const query = grid.query++;
  let best = radius * radius;
  let bestTriangle = -1;
  let bu = 0, bv = 0, bw = 0, bInside = 0;
  // Cells in rings of growing Chebyshev distance around p's cell; a ring, and any cell, whose
  // box is farther than the best hit so far is skipped, so near points cost a few cells.
  const cx = Math.floor((px - origin[0]) / cellSize), cy = Math.floor((py - origin[1]) / cellSize), cz = Math.floor((pz - origin[2]) / cellSize);
  // Rings are capped at the grid's extent seen from p (no cell lies farther), so a search
  // with a huge radius ends once the whole grid was covered; only a ring's shell is visited.
  const reach = Math.max(cx, dims[0] - 1 - cx, cy, dims[1] - 1 - cy, cz, dims[2] - 1 - cz);
  const rings = Math.min(Math.ceil(radius / cellSize), Math.max(0, reach));
  for (let ring = 0; ring <= rings; ring++) {
    const near = (ring - 1) * cellSize;
    if (ring > 1 && near * near >= best) break;
    for (let z = Math.max(0, cz - ring); z <= Math.min(dims[2] - 1, cz + ring); z++) {
      const dz = Math.max(origin[2] + z * cellSize - pz, pz - (origin[2] + (z + 1) * cellSize), 0);
      const zShell = z === cz - ring || z === cz + ring;
      for (let y = Math.max(0, cy - ring); y <= Math.min(dims[1] - 1, cy + ring); y++) {
        const dy = Math.max(origin[1] + y * cellSize - py, py - (origin[1] + (y + 1) * cellSize), 0);
        // Inside the shell's z and y faces only its two x ends belong to the ring.
        const step = zShell || y === cy - ring || y === cy + ring ? 1 : 2 * ring;
        for (let x = step === 1 ? Math.max(0, cx - ring) : cx - ring; x <= Math.min(dims[0] - 1, cx + ring); x += step) {
          if (x < 0) continue;
          const dx = Math.max(origin[0] + x * cellSize - px, px - (origin[0] + (x + 1) * cellSize), 0);
          if (dx * dx + dy * dy + dz * dz >= best) continue;
          const cell = (z * dims[1] + y) * dims[0] + x;
          for (let k = grid.cellStart[cell]; k < grid.cellStart[cell + 1]; k++) {
            const t = grid.cellTriangles[k];
            if (grid.stamp[t] === query) continue;
            grid.stamp[t] = query;
            const d = closestOnTriangle(px, py, pz, grid.triangles, t, weights);
            if (d < best) {
              best = d;
              bestTriangle = t;
              bu = weights[0]; bv = weights[1]; bw = weights[2]; bInside = weights[3];
            }
          }
        }
      }
    }
  }
  out.found = bestTriangle >= 0;
  if (!out.found) return out;
  out.triangle = bestTriangle;
  const a = 3 * faces[3 * bestTriangle], b = 3 * faces[3 * bestTriangle + 1], c = 3 * faces[3 * bestTriangle + 2];
  // Inside a face its own normal gives the side; on an edge or corner the vertex normals
  // interpolated there (a pseudonormal that needs no edge table).
  const n = grid.normals;
  let nx = bu * n[a] + bv * n[b] + bw * n[c], ny = bu * n[a + 1] + bv * n[b + 1] + bw * n[c + 1], nz = bu * n[a + 2] + bv * n[b + 2] + bw * n[c + 2];
  if (bInside) {
    const o = TRIANGLE_STRIDE * bestTriangle;
    nx = grid.triangles[o + 12]; ny = grid.triangles[o + 13]; nz = grid.triangles[o + 14];
  }
  let length = Math.sqrt(nx * nx + ny * ny + nz * nz);
  if (length === 0) length = 1;
  nx /= length; ny /= length; nz /= length;
  out.point[0] = bu * positions[a] + bv * positions[b] + bw * positions[c];
  out.point[1] = bu * positions[a + 1] + bv * positions[b + 1] + bw * positions[c + 1];
  out.point[2] = bu * positions[a + 2] + bv * positions[b + 2] + bw * positions[c + 2];
  out.normal[0] = nx; out.normal[1] = ny; out.normal[2] = nz;
  out.distance = Math.sqrt(best);
  return out;
}
