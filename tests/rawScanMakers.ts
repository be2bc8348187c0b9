/** Raw scans made from the example scan (public/examples/female-a.obj: the model's frame, metres,
 * z up, −y the front) the way scanners hand them over, for the page's raw-scan tests: its
 * triangles' centroids as a binary PLY point cloud turned to Y-up and written in mm; the mesh as
 * a binary STL; and a sphere, which is no body. Plain node (no vitest, no Playwright), so both
 * test kinds use it; paths are from the repository's root, where both run. */
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';

export interface Mesh {
  positions: Float32Array;
  faces: Uint32Array;
}

/** The example OBJ's vertices and triangles (its "v" and "f" lines; 1-based, "a/b/c" corners). */
export function exampleMesh(file = 'female-a.obj'): Mesh {
  const text = readFileSync(resolve('public/examples', file), 'utf8');
  const positions: number[] = [];
  const faces: number[] = [];
  for (const line of text.split('\n')) {
    const parts = line.trim().split(/\s+/);
    if (parts[0] === 'v') positions.push(Number(parts[1]), Number(parts[2]), Number(parts[3]));
    else if (parts[0] === 'f') {
      const corners = parts.slice(1).map((c) => Number(c.split('/')[0]) - 1);
      for (let k = 1; k + 1 < corners.length; k++) faces.push(corners[0], corners[k], corners[k + 1]);
    }
  }
  return { positions: Float32Array.from(positions), faces: Uint32Array.from(faces) };
}

/** Each triangle's centroid: a point cloud of another count than the template's vertices. */
export function triangleCentroids(mesh: Mesh): Float32Array {
  const out = new Float32Array(mesh.faces.length);
  for (let f = 0; f < mesh.faces.length; f += 3) {
    for (let k = 0; k < 3; k++) {
      out[f + k] = (mesh.positions[3 * mesh.faces[f] + k] + mesh.positions[3 * mesh.faces[f + 1] + k] + mesh.positions[3 * mesh.faces[f + 2] + k]) / 3;
    }
  }
  return out;
}

/** Model frame (z up, −y front) to a Y-up file facing +z, scaled: file = s · (x, z, −y). */
export function toYUp(points: Float32Array, scale: number): Float32Array {
  const out = new Float32Array(points.length);
  for (let i = 0; i < points.length; i += 3) {
    out[i] = scale * points[i];
    out[i + 1] = scale * points[i + 2];
    out[i + 2] = -scale * points[i + 1];
  }
  return out;
}

/** A binary little-endian PLY of points alone. */
export function binaryPointCloudPly(points: Float32Array): Uint8Array {
  const n = points.length / 3;
  const header = new TextEncoder().encode(['ply', 'format binary_little_endian 1.0', 'comment made by the raw-scan tests',
    `element vertex ${n}`, 'property float x', 'property float y', 'property float z', 'end_header', ''].join('\n'));
  const out = new Uint8Array(header.length + 12 * n);
  out.set(header, 0);
  const view = new DataView(out.buffer, header.length);
  for (let i = 0; i < 3 * n; i++) view.setFloat32(4 * i, points[i], true);
  return out;
}

/** A binary STL of a mesh (normals left zero, as many exporters write them). */
export function binaryStl(mesh: Mesh): Uint8Array {
  const count = mesh.faces.length / 3;
  const view = new DataView(new ArrayBuffer(84 + 50 * count));
  new Uint8Array(view.buffer).set(new TextEncoder().encode('binary STL made by the raw-scan tests'));
  view.setUint32(80, count, true);
  for (let t = 0; t < count; t++) {
    for (let c = 0; c < 3; c++) {
      for (let k = 0; k < 3; k++) view.setFloat32(84 + 50 * t + 12 + 12 * c + 4 * k, mesh.positions[3 * mesh.faces[3 * t + c] + k], true);
    }
  }
  return new Uint8Array(view.buffer);
}

/** Points on a sphere of `radiusM` (a Fibonacci lattice), resting on z = 0. */
export function spherePoints(count: number, radiusM: number): Float32Array {
  const out = new Float32Array(3 * count);
  const golden = Math.PI * (3 - Math.sqrt(5));
  for (let i = 0; i < count; i++) {
    const z = 1 - (2 * (i + 0.5)) / count;
    const r = Math.sqrt(1 - z * z);
    out[3 * i] = radiusM * r * Math.cos(golden * i);
    out[3 * i + 1] = radiusM * r * Math.sin(golden * i);
    out[3 * i + 2] = radiusM * (z + 1);
  }
  return out;
}
