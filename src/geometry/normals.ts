/** Per-vertex normals for meshes whose positions change every frame and whose faces never do:
 * two flat loops over typed arrays, far cheaper than three's computeVertexNormals on 27k faces. */

/** Area-weighted vertex normals (unit length) into `out` (3V). Each face's cross product is added
 * to its three corners in one pass over the faces, then each vertex is normalized: about 3x
 * faster in V8 than gathering face normals through a vertex -> face incidence (2 passes and an
 * indirection), measured on the 27k-face skin. */
export function vertexNormals(positions: Float32Array, triangles: Uint32Array | Int32Array,
  out: Float32Array = new Float32Array(positions.length)): Float32Array {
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
