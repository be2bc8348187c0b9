/** A raw scan from glTF 2.0: a .gltf JSON file whose buffers are embedded as base64 data
 * URIs, or a binary .glb (JSON chunk + BIN chunk). Every mesh the default scene reaches is
 * taken: its primitives' POSITION (float) and indices, each node's transform (matrix or
 * translation/rotation/scale) applied down the node tree. Triangle lists, strips and fans
 * become triangles; point primitives are points; lines are skipped. Refused with a message:
 * Draco (unless an uncompressed copy is there too) or meshopt compression, external buffer
 * files, quantized or sparse positions. */
import { ScanError } from '../scanError';
import { GrowableFloat32, GrowableUint32 } from './growable';
import { checkRawScan, checkVertexCount } from './rawChecks';
import { formatCount, type RawScan, type ReadProgress } from './rawScan';

interface GltfAccessor {
  bufferView?: number;
  byteOffset?: number;
  componentType: number;
  count: number;
  type: string;
  normalized?: boolean;
  sparse?: unknown;
}
interface GltfBufferView { buffer: number; byteOffset?: number; byteLength: number; byteStride?: number }
interface GltfPrimitive { attributes: Record<string, number>; indices?: number; mode?: number; extensions?: Record<string, unknown> }
interface GltfNode { mesh?: number; children?: number[]; matrix?: number[]; translation?: number[]; rotation?: number[]; scale?: number[] }
interface GltfDocument {
  asset?: { version?: string };
  extensionsRequired?: string[];
  extensionsUsed?: string[];
  buffers?: { uri?: string; byteLength: number }[];
  bufferViews?: GltfBufferView[];
  accessors?: GltfAccessor[];
  meshes?: { primitives: GltfPrimitive[] }[];
  nodes?: GltfNode[];
  scenes?: { nodes?: number[] }[];
  scene?: number;
}

/** Compression whose data this reader cannot decode. A file may list Draco as used (not
 * required) and still carry plain data beside it, which is read; meshopt's fallback buffers
 * may be empty, so meshopt is refused whenever it is used. */
const COMPRESSION: Record<string, string> = {
  KHR_draco_mesh_compression: 'Draco mesh compression',
  EXT_meshopt_compression: 'meshopt compression',
  KHR_meshopt_compression: 'meshopt compression',
};
const ALWAYS_REFUSED = new Set(['EXT_meshopt_compression', 'KHR_meshopt_compression']);

const unsupported = (what: string): ScanError =>
  new ScanError('unknown-format', `the glTF file uses ${what}, which is not supported: export it again without it ` +
    '(as a plain glTF 2.0 or GLB mesh)');

const malformed = (what: string): ScanError => new ScanError('malformed', `the glTF file is damaged: ${what}`);

type Mat4 = Float64Array; // column-major, as glTF stores it

function nodeMatrix(node: GltfNode): Mat4 {
  if (node.matrix) {
    if (node.matrix.length !== 16 || node.matrix.some((v) => !Number.isFinite(v))) throw malformed('a node matrix is not 16 numbers');
    return Float64Array.from(node.matrix);
  }
  const [tx, ty, tz] = node.translation ?? [0, 0, 0];
  const [qx, qy, qz, qw] = node.rotation ?? [0, 0, 0, 1];
  const [sx, sy, sz] = node.scale ?? [1, 1, 1];
  const m = new Float64Array(16);
  m[0] = (1 - 2 * (qy * qy + qz * qz)) * sx;
  m[1] = 2 * (qx * qy + qz * qw) * sx;
  m[2] = 2 * (qx * qz - qy * qw) * sx;
  m[4] = 2 * (qx * qy - qz * qw) * sy;
  m[5] = (1 - 2 * (qx * qx + qz * qz)) * sy;
  m[6] = 2 * (qy * qz + qx * qw) * sy;
  m[8] = 2 * (qx * qz + qy * qw) * sz;
  m[9] = 2 * (qy * qz - qx * qw) * sz;
  m[10] = (1 - 2 * (qx * qx + qy * qy)) * sz;
  m[12] = tx; m[13] = ty; m[14] = tz; m[15] = 1;
  return m;
}

function multiply(a: Mat4, b: Mat4): Mat4 {
  const out = new Float64Array(16);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
    let s = 0;
    for (let k = 0; k < 4; k++) s += a[4 * k + r] * b[4 * c + k];
    out[4 * c + r] = s;
  }
  return out;
}

const IDENTITY: Mat4 = Float64Array.from([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
const COMPONENT_BYTES: Record<number, number> = { 5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4 };

function decodeDataUri(uri: string, index: number): Uint8Array {
  const match = /^data:[^;,]*(;base64)?,(.*)$/s.exec(uri);
  if (!match) {
    throw new ScanError('unknown-format', `the glTF file keeps buffer ${index} in an external file ("${uri.slice(0, 60)}"), which cannot ` +
      'be read from a single file: save the scan as GLB or as glTF with embedded buffers');
  }
  if (!match[1]) throw unsupported('a data URI that is not base64');
  let binary: string;
  try {
    binary = atob(match[2]);
  } catch {
    throw malformed(`buffer ${index} is not valid base64`);
  }
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

class GltfMeshes {
  readonly positions = new GrowableFloat32();
  readonly triangles = new GrowableUint32();
  readonly notes: string[] = [];
  private skippedLines = 0;
  private uncompressed = 0;

  constructor(private readonly doc: GltfDocument, private readonly buffers: Uint8Array[]) {}

  /** The bytes of an accessor's elements: the view, its stride, and the element size. */
  private accessor(index: number, what: string): { accessor: GltfAccessor; view: DataView; stride: number; base: number } {
    const accessor = this.doc.accessors?.[index];
    if (!accessor) throw malformed(`${what} names accessor ${index}, which does not exist`);
    if (accessor.sparse !== undefined) throw unsupported('sparse accessors');
    if (accessor.bufferView === undefined) throw malformed(`accessor ${index} has no buffer view`);
    const bufferView = this.doc.bufferViews?.[accessor.bufferView];
    if (!bufferView) throw malformed(`accessor ${index} names buffer view ${accessor.bufferView}, which does not exist`);
    const buffer = this.buffers[bufferView.buffer];
    if (!buffer) throw malformed(`buffer view ${accessor.bufferView} names buffer ${bufferView.buffer}, which does not exist`);
    const components = accessor.type === 'VEC3' ? 3 : accessor.type === 'SCALAR' ? 1 : 0;
    const size = COMPONENT_BYTES[accessor.componentType];
    if (components === 0 || size === undefined) throw malformed(`accessor ${index} has type ${accessor.type} of component ${accessor.componentType}`);
    const stride = bufferView.byteStride ?? components * size;
    const base = (bufferView.byteOffset ?? 0) + (accessor.byteOffset ?? 0);
    const end = accessor.count > 0 ? base + stride * (accessor.count - 1) + components * size : base;
    if (end > (bufferView.byteOffset ?? 0) + bufferView.byteLength || end > buffer.byteLength) {
      throw new ScanError('truncated', `the glTF file's accessor ${index} needs ${formatCount(end)} bytes of buffer ${bufferView.buffer}, ` +
        `which holds ${formatCount(buffer.byteLength)} (file truncated or counts wrong)`);
    }
    return { accessor, view: new DataView(buffer.buffer, buffer.byteOffset, buffer.byteLength), stride, base };
  }

  addPrimitive(primitive: GltfPrimitive, world: Mat4): void {
    const compressed = Object.keys(primitive.extensions ?? {}).filter((name) => name in COMPRESSION);
    if (compressed.length > 0) {
      const position = this.doc.accessors?.[primitive.attributes.POSITION];
      if (!position || position.bufferView === undefined) throw unsupported(COMPRESSION[compressed[0]]);
      this.uncompressed++;
    }
    const mode = primitive.mode ?? 4;
    if (mode === 1 || mode === 2 || mode === 3) {
      this.skippedLines++;
      return;
    }
    if (mode < 0 || mode > 6) throw malformed(`a primitive has mode ${mode}`);
    const positionIndex = primitive.attributes.POSITION;
    if (positionIndex === undefined) throw malformed('a primitive has no POSITION attribute');
    const { accessor, view, stride, base } = this.accessor(positionIndex, 'POSITION');
    if (accessor.type !== 'VEC3') throw malformed('POSITION is not a VEC3 accessor');
    if (accessor.componentType !== 5126) throw unsupported('quantized vertex positions (POSITION not float)');
    const first = this.positions.length / 3;
    checkVertexCount('the glTF file', first + accessor.count);
    const m = world;
    for (let v = 0; v < accessor.count; v++) {
      const at = base + v * stride;
      const x = view.getFloat32(at, true), y = view.getFloat32(at + 4, true), z = view.getFloat32(at + 8, true);
      this.positions.push3(
        m[0] * x + m[4] * y + m[8] * z + m[12],
        m[1] * x + m[5] * y + m[9] * z + m[13],
        m[2] * x + m[6] * y + m[10] * z + m[14],
      );
    }
    if (mode === 0) return;
    let indices: Uint32Array;
    if (primitive.indices !== undefined) {
      const read = this.accessor(primitive.indices, 'indices');
      if (read.accessor.type !== 'SCALAR') throw malformed('indices are not a SCALAR accessor');
      const size = COMPONENT_BYTES[read.accessor.componentType];
      if (![5121, 5123, 5125].includes(read.accessor.componentType)) throw malformed('indices are not unsigned whole numbers');
      indices = new Uint32Array(read.accessor.count);
      for (let i = 0; i < indices.length; i++) {
        const at = read.base + i * read.stride;
        indices[i] = size === 1 ? read.view.getUint8(at) : size === 2 ? read.view.getUint16(at, true) : read.view.getUint32(at, true);
      }
    } else {
      indices = Uint32Array.from({ length: accessor.count }, (_, i) => i);
    }
    for (let i = 0; i < indices.length; i++) {
      if (indices[i] >= accessor.count) {
        throw new ScanError('face-index', `the glTF file's primitive index ${formatCount(i)} refers to vertex ${formatCount(indices[i])}, ` +
          `but the primitive has ${formatCount(accessor.count)} vertices`);
      }
    }
    const add = (a: number, b: number, c: number): void => {
      this.triangles.push(first + a);
      this.triangles.push(first + b);
      this.triangles.push(first + c);
    };
    if (mode === 4) {
      if (indices.length % 3 !== 0) throw malformed(`a triangle list has ${formatCount(indices.length)} indices, not a multiple of three`);
      for (let i = 0; i < indices.length; i += 3) add(indices[i], indices[i + 1], indices[i + 2]);
    } else if (mode === 5) {
      for (let i = 0; i + 2 < indices.length; i++) {
        if (i % 2 === 0) add(indices[i], indices[i + 1], indices[i + 2]);
        else add(indices[i + 1], indices[i], indices[i + 2]);
      }
    } else {
      for (let i = 1; i + 1 < indices.length; i++) add(indices[0], indices[i], indices[i + 1]);
    }
  }

  addNode(index: number, parent: Mat4, depth: number): void {
    const node = this.doc.nodes?.[index];
    if (!node) throw malformed(`node ${index} does not exist`);
    if (depth > 64) throw malformed('the node tree is deeper than 64 levels (a node may be its own ancestor)');
    const world = multiply(parent, nodeMatrix(node));
    if (node.mesh !== undefined) {
      const mesh = this.doc.meshes?.[node.mesh];
      if (!mesh) throw malformed(`node ${index} names mesh ${node.mesh}, which does not exist`);
      for (const primitive of mesh.primitives) this.addPrimitive(primitive, world);
    }
    for (const child of node.children ?? []) this.addNode(child, world, depth + 1);
  }

  finishNotes(): void {
    if (this.skippedLines > 0) this.notes.push(`${this.skippedLines} line primitives were skipped`);
    if (this.uncompressed > 0) this.notes.push(`${this.uncompressed} Draco-compressed primitives were read from their uncompressed copy`);
  }
}

function readDocument(doc: GltfDocument, binChunk: Uint8Array | null, sourceFormat: 'gltf' | 'glb', progress?: ReadProgress): RawScan {
  if (typeof doc !== 'object' || doc === null || !doc.asset) throw malformed('it has no "asset" object (not a glTF document)');
  const version = doc.asset.version ?? '';
  if (!version.startsWith('2.')) throw new ScanError('unknown-format', `the glTF file is version "${version}"; only glTF 2.0 is read`);
  for (const name of doc.extensionsRequired ?? []) if (name in COMPRESSION) throw unsupported(COMPRESSION[name]);
  for (const name of doc.extensionsUsed ?? []) if (ALWAYS_REFUSED.has(name)) throw unsupported(COMPRESSION[name]);
  const buffers = (doc.buffers ?? []).map((buffer, i) => {
    if (buffer.uri === undefined) {
      if (i !== 0 || !binChunk) throw malformed(`buffer ${i} has no data`);
      return binChunk;
    }
    return decodeDataUri(buffer.uri, i);
  });
  progress?.(0.5);
  const meshes = new GltfMeshes(doc, buffers);
  const scene = doc.scenes?.[doc.scene ?? 0];
  if (scene) {
    for (const node of scene.nodes ?? []) meshes.addNode(node, IDENTITY, 0);
  } else {
    // No scene: every node that is nobody's child is a root.
    const children = new Set((doc.nodes ?? []).flatMap((n) => n.children ?? []));
    (doc.nodes ?? []).forEach((_, i) => { if (!children.has(i)) meshes.addNode(i, IDENTITY, 0); });
  }
  meshes.finishNotes();
  const positions = meshes.positions.toArray();
  if (positions.length === 0) throw new ScanError('empty', 'the glTF file contains no mesh vertices (no node of its scene holds a mesh)');
  const faces = meshes.triangles.length > 0 ? meshes.triangles.toArray() : null;
  checkRawScan('the glTF file', positions, faces);
  if (!faces) meshes.notes.push('the file holds no triangles: read as a point cloud');
  progress?.(1);
  return { positions, faces, sourceFormat, notes: meshes.notes };
}

function parseJson(text: string): GltfDocument {
  try {
    return JSON.parse(text) as GltfDocument;
  } catch (error) {
    throw malformed(`its JSON does not parse (${error instanceof Error ? error.message : String(error)}; file truncated?)`);
  }
}

export const isGlb = (bytes: Uint8Array): boolean =>
  bytes.length >= 4 && bytes[0] === 0x67 && bytes[1] === 0x6c && bytes[2] === 0x54 && bytes[3] === 0x46; // "glTF"

export function readRawGltf(text: string, progress?: ReadProgress): RawScan {
  return readDocument(parseJson(text), null, 'gltf', progress);
}

export function readRawGlb(bytes: Uint8Array, progress?: ReadProgress): RawScan {
  if (bytes.length < 20) throw new ScanError('truncated', `the GLB file is ${bytes.length} bytes, shorter than its header (file truncated)`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const version = view.getUint32(4, true);
  if (version !== 2) throw new ScanError('unknown-format', `the GLB file is version ${version}; only glTF 2.0 is read`);
  const length = view.getUint32(8, true);
  if (length > bytes.length) {
    throw new ScanError('truncated', `the GLB file says it is ${formatCount(length)} bytes long but holds ${formatCount(bytes.length)} (file truncated)`);
  }
  let json: GltfDocument | null = null;
  let bin: Uint8Array | null = null;
  let offset = 12;
  while (offset + 8 <= length) {
    const chunkLength = view.getUint32(offset, true);
    const type = view.getUint32(offset + 4, true);
    const start = offset + 8;
    if (start + chunkLength > length) throw new ScanError('truncated', 'the GLB file ends inside a chunk (file truncated)');
    const chunk = bytes.subarray(start, start + chunkLength);
    if (type === 0x4e4f534a /* JSON */) json = parseJson(new TextDecoder().decode(chunk));
    else if (type === 0x004e4942 /* BIN */ && !bin) bin = chunk;
    offset = start + chunkLength;
  }
  if (!json) throw malformed('the GLB file has no JSON chunk');
  progress?.(0.25);
  return readDocument(json, bin, 'glb', progress);
}
