/** Synthetic scans for the parser and import tests: a deterministic cloud shaped like a
 * standing person (1.7 m tall, z up), a meshed one (rings of vertices with triangles, feet at
 * z = 0, a nose in front), written as OBJ and PLY in every encoding. */

export function personCloud(count: number, seed = 7): Float32Array {
  const out = new Float32Array(3 * count);
  let s = seed;
  const rand = (): number => {
    s = (s * 1664525 + 1013904223) >>> 0;
    return s / 4294967296;
  };
  for (let i = 0; i < count; i++) {
    const z = 1.7 * rand();
    const a = 2 * Math.PI * rand();
    const r = 0.12 + 0.05 * Math.sin(3 * z);
    out[3 * i] = r * Math.cos(a) * 1.4;
    out[3 * i + 1] = r * Math.sin(a);
    out[3 * i + 2] = z;
  }
  return out;
}

const faceLines = (count: number): string[] => {
  const lines: string[] = [];
  for (let i = 0; i + 2 < count; i += 3) lines.push(`f ${i + 1} ${i + 2} ${i + 3}`);
  return lines;
};

/** A person-like mesh: `rings` rings of `segments` vertices from z = 0 to 1.7 m (an elliptic
 * tube, wider across x), with a nose on the front (−y) near the top and a belly at mid height,
 * and its triangles (0-based). `girth` scales the width (another person's shape). */
export function personMesh(rings = 40, segments = 24, girth = 1): { positions: Float32Array; faces: Uint32Array } {
  const positions = new Float32Array(3 * rings * segments);
  for (let i = 0; i < rings; i++) {
    const z = (1.7 * i) / (rings - 1);
    for (let j = 0; j < segments; j++) {
      const a = (2 * Math.PI * j) / segments;
      const front = Math.max(0, -Math.sin(a)) ** 4;
      const r = girth * (0.12 + 0.05 * Math.sin(3 * z)) + front * (0.05 * Math.exp(-(((z - 1.55) / 0.05) ** 2)) + 0.04 * Math.exp(-(((z - 1.0) / 0.15) ** 2)));
      const v = 3 * (i * segments + j);
      positions[v] = 1.4 * r * Math.cos(a);
      positions[v + 1] = r * Math.sin(a);
      positions[v + 2] = z;
    }
  }
  const faces: number[] = [];
  for (let i = 0; i + 1 < rings; i++) {
    for (let j = 0; j < segments; j++) {
      const v00 = i * segments + j, v01 = i * segments + ((j + 1) % segments);
      const v10 = v00 + segments, v11 = v01 + segments;
      faces.push(v00, v01, v11, v00, v11, v10);
    }
  }
  return { positions, faces: Uint32Array.from(faces) };
}

/** OBJ text; faces are the given triangles (0-based, written from 1), or the synthetic
 * `f 1 2 3`, `f 4 5 6`, … when none are given, or none with `withFaces` false. */
export function toObj(points: Float32Array, withFaces = true, faces?: ArrayLike<number>): string {
  const lines = ['# synthetic', 'o scan'];
  for (let i = 0; i < points.length; i += 3) lines.push(`v ${points[i]} ${points[i + 1]} ${points[i + 2]}`);
  lines.push('vn 0 0 1');
  if (withFaces && faces) {
    for (let f = 0; f < faces.length; f += 3) lines.push(`f ${faces[f] + 1} ${faces[f + 1] + 1} ${faces[f + 2] + 1}`);
  } else if (withFaces) lines.push(...faceLines(points.length / 3));
  return lines.join('\n') + '\n';
}

export function toAsciiPly(points: Float32Array): string {
  const n = points.length / 3;
  const faces = Math.floor(n / 3);
  const lines = ['ply', 'format ascii 1.0', 'comment synthetic', `element vertex ${n}`, 'property float x',
    'property float y', 'property float z', 'property uchar red', `element face ${faces}`,
    'property list uchar int vertex_indices', 'end_header'];
  for (let i = 0; i < n; i++) lines.push(`${points[3 * i]} ${points[3 * i + 1]} ${points[3 * i + 2]} 200`);
  for (let f = 0; f < faces; f++) lines.push(`3 ${3 * f} ${3 * f + 1} ${3 * f + 2}`);
  return lines.join('\n') + '\n';
}

/** Binary PLY with an extra element before the vertices (to check skipping) and faces after. */
export function toBinaryPly(points: Float32Array, little: boolean, coordType: 'float' | 'double' = 'float'): Uint8Array {
  const n = points.length / 3;
  const faces = Math.floor(n / 3);
  const header = ['ply', `format ${little ? 'binary_little_endian' : 'binary_big_endian'} 1.0`,
    'element camera 1', 'property list uchar float params', `element vertex ${n}`,
    `property ${coordType} x`, `property ${coordType} y`, `property ${coordType} z`, 'property ushort quality',
    `element face ${faces}`, 'property list uchar int vertex_indices', 'end_header', ''].join('\n');
  const head = new TextEncoder().encode(header);
  const size = coordType === 'float' ? 4 : 8;
  const body = new ArrayBuffer(1 + 8 + n * (3 * size + 2) + faces * 13);
  const view = new DataView(body);
  let at = 0;
  view.setUint8(at, 2); at += 1;
  view.setFloat32(at, 1.5, little); at += 4;
  view.setFloat32(at, -2.5, little); at += 4;
  for (let i = 0; i < n; i++) {
    for (let a = 0; a < 3; a++) {
      if (size === 4) view.setFloat32(at, points[3 * i + a], little);
      else view.setFloat64(at, points[3 * i + a], little);
      at += size;
    }
    view.setUint16(at, 7, little); at += 2;
  }
  for (let f = 0; f < faces; f++) {
    view.setUint8(at, 3); at += 1;
    for (let k = 0; k < 3; k++) { view.setInt32(at, 3 * f + k, little); at += 4; }
  }
  const out = new Uint8Array(head.length + body.byteLength);
  out.set(head, 0);
  out.set(new Uint8Array(body), head.length);
  return out;
}

/** Row-major rotation by `degrees` about axis 0 (x), 1 (y) or 2 (z). */
export function axisRotation(axis: 0 | 1 | 2, degrees: number): Float64Array {
  const c = Math.cos((degrees * Math.PI) / 180), s = Math.sin((degrees * Math.PI) / 180);
  const r = Float64Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1]);
  const [i, j] = ([[1, 2], [2, 0], [0, 1]] as const)[axis];
  r[4 * i] = c; r[3 * i + j] = -s; r[3 * j + i] = s; r[4 * j] = c;
  return r;
}

/** The points with a random `share` of the vertices swapped among themselves (1: all of them),
 * as a tool that re-indexes a mesh would leave them. */
export function permuteVertices(points: Float32Array, share: number, seed = 3): Float32Array {
  let s = seed;
  const rand = (): number => ((s = (s * 1664525 + 1013904223) >>> 0) / 4294967296);
  const n = points.length / 3;
  const chosen = Array.from({ length: n }, (_, i) => i).filter(() => share >= 1 || rand() < share);
  const order = chosen.slice();
  for (let i = order.length - 1; i > 0; i--) {
    const j = Math.floor(rand() * (i + 1));
    [order[i], order[j]] = [order[j], order[i]];
  }
  const out = points.slice();
  chosen.forEach((v, k) => out.set(points.subarray(3 * order[k], 3 * order[k] + 3), 3 * v));
  return out;
}
