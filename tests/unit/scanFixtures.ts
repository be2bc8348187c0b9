/** Synthetic scans for the parser tests: a deterministic cloud shaped like a standing person
 * (1.7 m tall, z up) written as OBJ and PLY in every encoding. */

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

export function toObj(points: Float32Array, withFaces = true): string {
  const lines = ['# synthetic', 'o scan'];
  for (let i = 0; i < points.length; i += 3) lines.push(`v ${points[i]} ${points[i + 1]} ${points[i + 2]}`);
  lines.push('vn 0 0 1');
  if (withFaces) lines.push(...faceLines(points.length / 3));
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
