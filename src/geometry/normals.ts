/** Per-vertex normals for meshes whose positions change every frame and whose faces never do.
 * The vertex -> face incidence is built once (CSR); each update is two flat loops over typed
 * arrays, far cheaper than three's computeVertexNormals on 27k faces. */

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

/** Area-weighted vertex normals (unit length) into `out` (3V). `faceNormals` is scratch (3F). */
export function vertexNormals(positions: Float32Array, triangles: Uint32Array | Int32Array,
  incidence: Incidence, out: Float32Array,
  faceNormals: Float32Array = new Float32Array(triangles.length)): Float32Array {
  for (let f = 0; f < triangles.length; f += 3) {
    const a = 3 * triangles[f];
    const b = 3 * triangles[f + 1];
    const c = 3 * triangles[f + 2];
    const ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
    const vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
    faceNormals[f] = uy * vz - uz * vy;
    faceNormals[f + 1] = uz * vx - ux * vz;
    faceNormals[f + 2] = ux * vy - uy * vx;
  }
  const { offsets, faces } = incidence;
  const vertexCount = offsets.length - 1;
  for (let v = 0; v < vertexCount; v++) {
    let x = 0;
    let y = 0;
    let z = 0;
    for (let i = offsets[v]; i < offsets[v + 1]; i++) {
      const f = 3 * faces[i];
      x += faceNormals[f];
      y += faceNormals[f + 1];
      z += faceNormals[f + 2];
    }
    const length = Math.hypot(x, y, z) || 1;
    out[3 * v] = x / length;
    out[3 * v + 1] = y / length;
    out[3 * v + 2] = z / length;
  }
  return out;
}
