/** Binary little-endian PLY of one mesh (float32 positions, int32 triangles), meters, z up.
 * Binary keeps the 64k-vertex bones at a fraction of the ASCII size. */
import type { MeshData } from './meshData';

export function writePly(mesh: MeshData): ArrayBuffer {
  const vertexCount = mesh.vertices.length / 3;
  const faceCount = mesh.faces.length / 3;
  const header = [
    'ply', 'format binary_little_endian 1.0', `comment TailorMe Web ${mesh.name} (meters, z up)`,
    `element vertex ${vertexCount}`, 'property float x', 'property float y', 'property float z',
    `element face ${faceCount}`, 'property list uchar int vertex_indices', 'end_header', '',
  ].join('\n');
  const headerBytes = new TextEncoder().encode(header);
  const size = headerBytes.length + vertexCount * 12 + faceCount * 13;
  const buffer = new ArrayBuffer(size);
  const bytes = new Uint8Array(buffer);
  bytes.set(headerBytes);
  const view = new DataView(buffer);
  let at = headerBytes.length;
  for (let i = 0; i < mesh.vertices.length; i++, at += 4) view.setFloat32(at, mesh.vertices[i], true);
  for (let f = 0; f < mesh.faces.length; f += 3) {
    view.setUint8(at, 3);
    at += 1;
    for (let c = 0; c < 3; c++, at += 4) view.setInt32(at, mesh.faces[f + c], true);
  }
  return buffer;
}
