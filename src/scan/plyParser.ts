/** Vertex positions from a PLY file: ascii, binary_little_endian or binary_big_endian. Reads
 * the header, takes x, y, z of the `vertex` element and skips everything else (other vertex
 * properties, faces, elements before or after the vertices), since a registered scan's
 * triangulation is the template's. */
import { ScanError } from './scanError';

type Encoding = 'ascii' | 'binary_little_endian' | 'binary_big_endian';

interface Property {
  name: string;
  type: string;
  /** Set for `property list <countType> <type> name`. */
  countType?: string;
}

interface Element {
  name: string;
  count: number;
  properties: Property[];
}

const TYPE_BYTES: Record<string, number> = {
  char: 1, uchar: 1, int8: 1, uint8: 1, short: 2, ushort: 2, int16: 2, uint16: 2,
  int: 4, uint: 4, int32: 4, uint32: 4, float: 4, float32: 4, double: 8, float64: 8,
};

function readScalar(view: DataView, offset: number, type: string, little: boolean): number {
  switch (type) {
    case 'char': case 'int8': return view.getInt8(offset);
    case 'uchar': case 'uint8': return view.getUint8(offset);
    case 'short': case 'int16': return view.getInt16(offset, little);
    case 'ushort': case 'uint16': return view.getUint16(offset, little);
    case 'int': case 'int32': return view.getInt32(offset, little);
    case 'uint': case 'uint32': return view.getUint32(offset, little);
    case 'float': case 'float32': return view.getFloat32(offset, little);
    default: return view.getFloat64(offset, little);
  }
}

interface Header {
  encoding: Encoding;
  elements: Element[];
  /** Byte offset of the first data byte after `end_header\n`. */
  dataOffset: number;
}

function parseHeader(bytes: Uint8Array): Header {
  const limit = Math.min(bytes.length, 64 * 1024);
  const head = new TextDecoder('latin1').decode(bytes.subarray(0, limit));
  const marker = head.search(/end_header\r?\n/);
  if (marker < 0) throw new ScanError('truncated', 'PLY header has no end_header line (file truncated or not a PLY)');
  const dataOffset = marker + head.slice(marker).indexOf('\n') + 1;
  const lines = head.slice(0, marker).split(/\r?\n/).map((l) => l.trim()).filter((l) => l.length > 0);
  if (lines[0] !== 'ply') throw new ScanError('unknown-format', 'not a PLY file: the first line must be "ply"');
  let encoding: Encoding | null = null;
  const elements: Element[] = [];
  for (const line of lines.slice(1)) {
    const fields = line.split(/\s+/);
    if (fields[0] === 'format') {
      if (fields[1] !== 'ascii' && fields[1] !== 'binary_little_endian' && fields[1] !== 'binary_big_endian') {
        throw new ScanError('malformed', `PLY format "${fields[1]}" is not ascii, binary_little_endian or binary_big_endian`);
      }
      encoding = fields[1];
    } else if (fields[0] === 'element') {
      const count = Number(fields[2]);
      if (!Number.isInteger(count) || count < 0) throw new ScanError('malformed', `PLY element "${fields[1]}" has a bad count "${fields[2]}"`);
      elements.push({ name: fields[1], count, properties: [] });
    } else if (fields[0] === 'property') {
      const element = elements[elements.length - 1];
      if (!element) throw new ScanError('malformed', 'PLY property before any element');
      const property: Property = fields[1] === 'list'
        ? { countType: fields[2], type: fields[3], name: fields[4] }
        : { type: fields[1], name: fields[2] };
      for (const type of [property.type, property.countType]) {
        if (type !== undefined && !(type in TYPE_BYTES)) throw new ScanError('malformed', `PLY property type "${type}" is unknown`);
      }
      element.properties.push(property);
    }
  }
  if (!encoding) throw new ScanError('malformed', 'PLY header has no format line');
  return { encoding, elements, dataOffset };
}

function vertexColumns(element: Element): [number, number, number] {
  const index = (name: string): number => {
    const i = element.properties.findIndex((p) => p.name === name && p.countType === undefined);
    if (i < 0) throw new ScanError('malformed', `PLY vertex element has no "${name}" property`);
    return i;
  };
  return [index('x'), index('y'), index('z')];
}

/** Reads every element, so a file cut anywhere (even in the faces) is reported as truncated. */
function parseAscii(bytes: Uint8Array, header: Header): Float32Array {
  const text = new TextDecoder('latin1').decode(bytes.subarray(header.dataOffset));
  const tokens = text.split(/\s+/).filter((t) => t.length > 0);
  let at = 0;
  const next = (): number => {
    if (at >= tokens.length) throw new ScanError('truncated', 'PLY data ends early (file truncated)');
    const token = tokens[at++];
    const value = Number(token);
    if (Number.isNaN(value) && !/^[+-]?(nan|inf|infinity)$/i.test(token)) {
      throw new ScanError('malformed', `PLY value "${token.slice(0, 30)}" is not a number`);
    }
    return value;
  };
  let vertices: Float32Array | null = null;
  for (const element of header.elements) {
    if (element.name === 'vertex' && !vertices) {
      const columns = vertexColumns(element);
      const out = new Float32Array(3 * element.count);
      const row = new Float64Array(element.properties.length);
      for (let v = 0; v < element.count; v++) {
        element.properties.forEach((p, k) => {
          if (p.countType !== undefined) {
            const n = next();
            for (let j = 0; j < n; j++) next();
          } else row[k] = next();
        });
        out[3 * v] = row[columns[0]];
        out[3 * v + 1] = row[columns[1]];
        out[3 * v + 2] = row[columns[2]];
      }
      vertices = out;
      continue;
    }
    for (let v = 0; v < element.count; v++) {
      for (const p of element.properties) {
        const n = p.countType !== undefined ? next() : 1;
        for (let j = 0; j < n; j++) next();
      }
    }
  }
  if (!vertices) throw new ScanError('malformed', 'PLY file has no vertex element');
  return vertices;
}

function parseBinary(bytes: Uint8Array, header: Header): Float32Array {
  const little = header.encoding === 'binary_little_endian';
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let offset = header.dataOffset;
  const need = (n: number): void => {
    if (offset + n > bytes.byteLength) throw new ScanError('truncated', 'PLY data ends early (file truncated)');
  };
  let vertices: Float32Array | null = null;
  for (const element of header.elements) {
    const isVertex: boolean = element.name === 'vertex' && vertices === null;
    const columns = isVertex ? vertexColumns(element) : null;
    const out: Float32Array | null = isVertex ? new Float32Array(3 * element.count) : null;
    for (let v = 0; v < element.count; v++) {
      for (let k = 0; k < element.properties.length; k++) {
        const p = element.properties[k];
        if (p.countType !== undefined) {
          need(TYPE_BYTES[p.countType]);
          const n = readScalar(view, offset, p.countType, little);
          offset += TYPE_BYTES[p.countType];
          need(n * TYPE_BYTES[p.type]);
          offset += n * TYPE_BYTES[p.type];
          continue;
        }
        const size = TYPE_BYTES[p.type];
        need(size);
        if (out && columns) {
          const axis = columns.indexOf(k);
          if (axis >= 0) out[3 * v + axis] = readScalar(view, offset, p.type, little);
        }
        offset += size;
      }
    }
    if (out) vertices = out;
  }
  if (!vertices) throw new ScanError('malformed', 'PLY file has no vertex element');
  return vertices;
}

export function parsePlyPositions(bytes: Uint8Array): Float32Array {
  const header = parseHeader(bytes);
  return header.encoding === 'ascii' ? parseAscii(bytes, header) : parseBinary(bytes, header);
}
