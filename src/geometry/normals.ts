/** Per-vertex normals for meshes whose positions change every frame and whose faces never do.
 * Each update is two flat loops over typed arrays, far cheaper than three's
 * computeVertexNormals on 27k faces. The vertex -> face incidence (CSR) is still built for
 * callers that keep it; the normals no longer need it. */

export interface Incidence {
  /** offsets[v]..offsets[v+1] index into faces of vertex v. */
  offsets: Uint32Array;
  faces: Uint32Array;
}

export function buildIncidence(triangles: Uint32Array | Int32Array, vertexCount: number): Incidence {
  const counts = new Uint32Array(vertexCount + 1);
  for (let i = 0; i < triangles.length; i++) counts[triangles[i] + 1]++;
  for (let v = 0; v < vertexCount; v++) counts[v + 1] += counts[v];
  const offsets = counts.slice();
  const cursor = counts.slice(0, vertexCount);
  const faces = new Uint32Array(triangles.length);
  for (let i = 0; i < triangles.length; i++) faces[cursor[triangles[i]]++] = (i / 3) | 0;
  return { offsets, faces };
}

/** Area-weighted vertex normals (unit length) into `out` (3V). Each face's cross product is added
 * to its three corners in one pass over the faces, then each vertex is normalized: about 3x
 * faster in V8 than gathering face normals through the incidence (2 passes and an indirection),
 * measured on the 27k-face skin. `incidence` and `faceNormals` are kept for callers built
 * around the gather form; neither is needed. */
export function vertexNormals(positions: Float32Array, triangles: Uint32Array | Int32Array,
  _incidence: Incidence | null, out: Float32Array, _faceNormals?: Float32Array): Float32Array {
  out.fill(0);
  const p = positions;
  for (let f = 0; f < triangles.length; f += 3) {
    const a = 3 * triangles[f];
    const b = 3 * triangles[f + 1];
    const c = 3 * triangles[f + 2];
    const ax = p[a], ay = p[a + 1], az = p[a + 2];
    const ux = p[b] - ax, uy = p[b + 1] - ay, uz = p[b + 2] - az;
    const vx = p[c] - ax, vy = p[c + 1] - ay, vz = p[c + 2] - az;
    const nx = uy * vz - uz * vy;
    const ny = uz * vx - ux * vz;
    const nz = ux * vy - uy * vx;
    out[a] += nx; out[a + 1] += ny; out[a + 2] += nz;
    out[b] += nx; out[b + 1] += ny; out[b + 2] += nz;
    out[c] += nx; out[c + 1] += ny; out[c + 2] += nz;
  }
  for (let i = 0; i < out.length; i += 3) {
    const x = out[i], y = out[i + 1], z = out[i + 2];
    const scale = 1 / (Math.sqrt(x * x + y * y + z * z) || 1);
    out[i] = x * scale;
    out[i + 1] = y * scale;
    out[i + 2] = z * scale;
  }
  return out;
}
