/** Small hand-made raw-scan files in every format the raw readers take: a square (a quad,
 * split into two triangles) and a triangle beside it, five vertices, and writers that turn
 * any points and triangles into binary STL, PLY and GLB for the larger checks. */

/** Vertices 1–4 a unit square at z = 0, vertex 5 above it; a quad 1-2-3-4 and a triangle 2-5-3. */
export const SQUARE = Float32Array.from([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 1, 0.5, 1]);
/** The square's quad as a fan from its first corner, then the triangle (0-based). */
export const SQUARE_TRIANGLES = [0, 1, 2, 0, 2, 3, 1, 4, 2];

export const SQUARE_OBJ = [
  '# hand-made', 'mtllib scan.mtl', 'o scan', 'g body',
  'v 0 0 0 0.5 0.5 0.5', 'v 1 0 0 0.5 0.5 0.5', 'v 1 1 0', 'v 0 1 0', 'v 1 0.5 1',
  'vt 0 0', 'vn 0 0 1', 'usemtl skin', 's 1',
  'f 1/1/1 2/1/1 3/1/1 4/1/1', 'f -4//1 -1//1 -3//1', 'l 1 2', '',
].join('\n');

export const enc = (text: string): Uint8Array => new TextEncoder().encode(text);

export function concat(...parts: Uint8Array[]): Uint8Array {
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

/** ASCII PLY with the properties in the order z, x, nx, y, red and a face list of uint8/int32. */
export function squareAsciiPly(withFaces = true): Uint8Array {
  const lines = ['ply', 'format ascii 1.0', 'comment hand-made', 'element vertex 5', 'property float z', 'property float x',
    'property float nx', 'property double y', 'property uchar red'];
  if (withFaces) lines.push('element face 2', 'property list uint8 int32 vertex_indices', 'property uchar flags');
  lines.push('end_header');
  for (let v = 0; v < 5; v++) lines.push(`${SQUARE[3 * v + 2]} ${SQUARE[3 * v]} 0.0 ${SQUARE[3 * v + 1]} 200`);
  if (withFaces) lines.push('4 0 1 2 3 7', '3 1 4 2 7');
  return enc(lines.join('\n') + '\n');
}

/** Binary PLY: a camera element before the vertices, double coordinates after a uint16
 * quality, faces with a uint32 count and uint32 corners, an edge element after. */
export function squareBinaryPly(little: boolean, options: { withFaces?: boolean; vertexCount?: number; nanAt?: number } = {}): Uint8Array {
  const withFaces = options.withFaces ?? true;
  const header = ['ply', `format ${little ? 'binary_little_endian' : 'binary_big_endian'} 1.0`, 'element camera 1',
    'property list uchar float params', `element vertex ${options.vertexCount ?? 5}`, 'property ushort quality', 'property double x',
    'property double y', 'property double z'];
  if (withFaces) header.push('element face 2', 'property list uint32 uint32 vertex_indices');
  header.push('element edge 1', 'property int vertex1', 'property int vertex2', 'end_header', '');
  const body = new DataView(new ArrayBuffer(1 + 8 + 5 * 26 + (withFaces ? 4 + 16 + 4 + 12 : 0) + 8));
  let at = 0;
  body.setUint8(at, 2); at += 1;
  body.setFloat32(at, 1.5, little); at += 4;
  body.setFloat32(at, 2.5, little); at += 4;
  for (let v = 0; v < 5; v++) {
    body.setUint16(at, 9, little); at += 2;
    for (let k = 0; k < 3; k++) {
      body.setFloat64(at, v === options.nanAt && k === 1 ? NaN : SQUARE[3 * v + k], little);
      at += 8;
    }
  }
  if (withFaces) {
    for (const face of [[0, 1, 2, 3], [1, 4, 2]]) {
      body.setUint32(at, face.length, little); at += 4;
      for (const c of face) { body.setUint32(at, c, little); at += 4; }
    }
  }
  body.setInt32(at, 0, little); at += 4;
  body.setInt32(at, 1, little);
  return concat(enc(header.join('\n')), new Uint8Array(body.buffer));
}

/** Binary STL of the triangles; `headerText` goes in the 80-byte header. */
export function binaryStl(points: Float32Array, triangles: ArrayLike<number>, headerText = 'hand-made binary STL'): Uint8Array {
  const count = triangles.length / 3;
  const view = new DataView(new ArrayBuffer(84 + 50 * count));
  new Uint8Array(view.buffer).set(enc(headerText).subarray(0, 80));
  view.setUint32(80, count, true);
  for (let t = 0; t < count; t++) {
    const at = 84 + 50 * t;
    for (let c = 0; c < 3; c++) for (let k = 0; k < 3; k++) view.setFloat32(at + 12 + 12 * c + 4 * k, points[3 * triangles[3 * t + c] + k], true);
  }
  return new Uint8Array(view.buffer);
}

export function asciiStl(points: Float32Array, triangles: ArrayLike<number>): string {
  const lines = ['solid scan'];
  for (let t = 0; t < triangles.length; t += 3) {
    lines.push('  facet normal 0 0 1', '    outer loop');
    for (let c = 0; c < 3; c++) {
      const v = triangles[t + c];
      lines.push(`      vertex ${points[3 * v]} ${points[3 * v + 1]} ${points[3 * v + 2]}`);
    }
    lines.push('    endloop', '  endfacet');
  }
  lines.push('endsolid scan');
  return lines.join('\n') + '\n';
}

export interface GltfParts {
  json: Record<string, unknown>;
  bin: Uint8Array;
}

/** A glTF document with one mesh (float positions, uint16 or uint32 indices) under a parent
 * node translated by (10, 0, 0) and scaled by 2, its child turned 90° about z. */
export function gltfParts(points: Float32Array, triangles: ArrayLike<number>): GltfParts {
  const wide = points.length / 3 > 65535;
  const indexBytes = wide ? 4 : 2;
  const positionBytes = points.length * 4;
  const indexLength = triangles.length * indexBytes;
  const padded = Math.ceil(indexLength / 4) * 4;
  const bin = new Uint8Array(positionBytes + padded);
  new Float32Array(bin.buffer, 0, points.length).set(points);
  const indices = new DataView(bin.buffer, positionBytes);
  for (let i = 0; i < triangles.length; i++) {
    if (wide) indices.setUint32(i * 4, triangles[i], true);
    else indices.setUint16(i * 2, triangles[i], true);
  }
  const s = Math.SQRT1_2;
  const json = {
    asset: { version: '2.0', generator: 'hand-made' },
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes: [{ translation: [10, 0, 0], scale: [2, 2, 2], children: [1] }, { rotation: [0, 0, s, s], mesh: 0 }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0 }, indices: 1, mode: 4 }] }],
    accessors: [
      { bufferView: 0, componentType: 5126, count: points.length / 3, type: 'VEC3' },
      { bufferView: 1, componentType: wide ? 5125 : 5123, count: triangles.length, type: 'SCALAR' },
    ],
    bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: positionBytes }, { buffer: 0, byteOffset: positionBytes, byteLength: indexLength }],
    buffers: [{ byteLength: bin.length }],
  };
  return { json, bin };
}

/** Where gltfParts' node transforms put a point: scale 2 of a 90° turn about z, then +10 in x. */
export const gltfPlaced = (x: number, y: number, z: number): [number, number, number] => [10 - 2 * y, 2 * x, 2 * z];

export function gltfText(parts: GltfParts): string {
  const json = structuredClone(parts.json) as { buffers: { uri?: string }[] };
  json.buffers[0].uri = `data:application/octet-stream;base64,${Buffer.from(parts.bin).toString('base64')}`;
  return JSON.stringify(json);
}

export function glb(parts: GltfParts): Uint8Array {
  let text = JSON.stringify(parts.json);
  while (text.length % 4 !== 0) text += ' ';
  const json = enc(text);
  const total = 12 + 8 + json.length + 8 + parts.bin.length;
  const out = new Uint8Array(total);
  const view = new DataView(out.buffer);
  view.setUint32(0, 0x46546c67, true);
  view.setUint32(4, 2, true);
  view.setUint32(8, total, true);
  view.setUint32(12, json.length, true);
  view.setUint32(16, 0x4e4f534a, true);
  out.set(json, 20);
  view.setUint32(20 + json.length, parts.bin.length, true);
  view.setUint32(24 + json.length, 0x004e4942, true);
  out.set(parts.bin, 28 + json.length);
  return out;
}
