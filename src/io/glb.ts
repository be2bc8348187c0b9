/** Binary glTF 2.0 (GLB) of several meshes, one node each, with a base-colour material.
 * Positions are stored as the model has them (meters, z up); each node carries a rotation of
 * -90 degrees about x, so glTF viewers (y up) show the body upright. */
import type { MeshData } from './meshData';

const Z_UP_TO_Y_UP: [number, number, number, number] = [-Math.SQRT1_2, 0, 0, Math.SQRT1_2];
const FLOAT = 5126;
const UNSIGNED_INT = 5125;
const ARRAY_BUFFER = 34962;
const ELEMENT_ARRAY_BUFFER = 34963;

const pad4 = (n: number): number => (n + 3) & ~3;

export function writeGlb(meshes: readonly MeshData[]): ArrayBuffer {
  const bufferViews: object[] = [];
  const accessors: object[] = [];
  const gltfMeshes: object[] = [];
  const materials: object[] = [];
  const nodes: object[] = [];
  const chunks: { offset: number; bytes: Uint8Array }[] = [];
  let binLength = 0;
  const addView = (bytes: Uint8Array, target: number): number => {
    chunks.push({ offset: binLength, bytes });
    bufferViews.push({ buffer: 0, byteOffset: binLength, byteLength: bytes.byteLength, target });
    binLength = pad4(binLength + bytes.byteLength);
    return bufferViews.length - 1;
  };

  meshes.forEach((mesh, m) => {
    const positions = new Float32Array(mesh.vertices);
    const min = [Infinity, Infinity, Infinity];
    const max = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < positions.length; i++) {
      min[i % 3] = Math.min(min[i % 3], positions[i]);
      max[i % 3] = Math.max(max[i % 3], positions[i]);
    }
    const positionView = addView(new Uint8Array(positions.buffer), ARRAY_BUFFER);
    accessors.push({ bufferView: positionView, componentType: FLOAT, count: positions.length / 3, type: 'VEC3', min, max });
    const indices = Uint32Array.from(mesh.faces);
    const indexView = addView(new Uint8Array(indices.buffer), ELEMENT_ARRAY_BUFFER);
    accessors.push({ bufferView: indexView, componentType: UNSIGNED_INT, count: indices.length, type: 'SCALAR' });
    const [r, g, b] = mesh.color ?? [0.8, 0.8, 0.8];
    materials.push({ name: mesh.name, pbrMetallicRoughness: { baseColorFactor: [r, g, b, 1], metallicFactor: 0, roughnessFactor: 0.7 } });
    gltfMeshes.push({ name: mesh.name, primitives: [{ attributes: { POSITION: 2 * m }, indices: 2 * m + 1, material: m, mode: 4 }] });
    nodes.push({ name: mesh.name, mesh: m, rotation: Z_UP_TO_Y_UP });
  });

  const json = {
    asset: { version: '2.0', generator: 'TailorMe Web' },
    scene: 0,
    scenes: [{ nodes: meshes.map((_, i) => i) }],
    nodes, meshes: gltfMeshes, materials, accessors, bufferViews,
    buffers: [{ byteLength: binLength }],
  };
  const jsonBytes = new TextEncoder().encode(JSON.stringify(json));
  const jsonLength = pad4(jsonBytes.length);
  const total = 12 + 8 + jsonLength + 8 + binLength;
  const out = new ArrayBuffer(total);
  const view = new DataView(out);
  const bytes = new Uint8Array(out);
  view.setUint32(0, 0x46546c67, true); // "glTF"
  view.setUint32(4, 2, true);
  view.setUint32(8, total, true);
  view.setUint32(12, jsonLength, true);
  view.setUint32(16, 0x4e4f534a, true); // "JSON"
  bytes.set(jsonBytes, 20);
  bytes.fill(0x20, 20 + jsonBytes.length, 20 + jsonLength);
  const binStart = 20 + jsonLength;
  view.setUint32(binStart, binLength, true);
  view.setUint32(binStart + 4, 0x004e4942, true); // "BIN\0"
  for (const chunk of chunks) bytes.set(chunk.bytes, binStart + 8 + chunk.offset);
  return out;
}

/** Reads back the positions of each mesh of a GLB written by writeGlb (for tests and checks). */
export function readGlbPositions(glb: ArrayBuffer): Float32Array[] {
  const view = new DataView(glb);
  if (view.getUint32(0, true) !== 0x46546c67) throw new Error('not a GLB file');
  const jsonLength = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(new Uint8Array(glb, 20, jsonLength))) as {
    meshes: { primitives: { attributes: { POSITION: number } }[] }[];
    accessors: { bufferView: number; count: number }[];
    bufferViews: { byteOffset: number; byteLength: number }[];
  };
  const binStart = 20 + jsonLength + 8;
  return json.meshes.map((mesh) => {
    const accessor = json.accessors[mesh.primitives[0].attributes.POSITION];
    const bufferView = json.bufferViews[accessor.bufferView];
    return new Float32Array(glb.slice(binStart + bufferView.byteOffset, binStart + bufferView.byteOffset + accessor.count * 12));
  });
}
