/** Vertex positions and faces from a PLY file: ascii, binary_little_endian or
 * binary_big_endian. Reads the header, takes x, y, z of the `vertex` element and the corner
 * lists of the `face` element (kept only to be checked against the template's, see
 * scanFaces.ts) and skips everything else (other properties, elements before or after). */
import { parseCoordinate } from './objParser';
import { cornerList, INTEGER_TYPES, parsePlyHeader, TYPE_BYTES, vertexColumns, type PlyHeader } from './plyHeader';
import { ScanError } from './scanError';
import { ScanFaces } from './scanFaces';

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


export interface PlyContents {
  positions: Float32Array;
  faces: ScanFaces | null;
}

/** Collects the vertices' box and the faces' corners while the data is read, and tells a
 * header that lists too few vertices from other damage: the rows after the last listed vertex
 * are then more vertices (coordinates near the others), not what the next element expects. */
class Reading {
  positions: Float32Array | null = null;
  vertexElement = -1;
  readonly corners: number[] = [];
  readonly sizes: number[] = [];
  private lo = [Infinity, Infinity, Infinity];
  private hi = [-Infinity, -Infinity, -Infinity];

  setVertices(positions: Float32Array, element: number): void {
    this.positions = positions;
    this.vertexElement = element;
    for (let i = 0; i < positions.length; i++) {
      const a = i % 3;
      if (positions[i] < this.lo[a]) this.lo[a] = positions[i];
      if (positions[i] > this.hi[a]) this.hi[a] = positions[i];
    }
  }

  /** Whether xyz could be one more vertex of this scan: finite and within the vertices' box
   * grown by its own size on every side. */
  looksLikeVertex(xyz: readonly number[]): boolean {
    return xyz.every((v, a) => {
      const size = Math.max(this.hi[a] - this.lo[a], 1e-9);
      return Number.isFinite(v) && v >= this.lo[a] - size && v <= this.hi[a] + size;
    });
  }

  tooFewVertices(): ScanError {
    const n = (this.positions?.length ?? 0) / 3;
    return new ScanError('malformed', `PLY: the header lists ${n.toLocaleString('en-US')} vertices but the file holds more data ` +
      '(more vertex rows than listed): fix the vertex count in the header');
  }

  faces(): ScanFaces | null {
    return this.sizes.length > 0 ? new ScanFaces(Int32Array.from(this.corners), Uint32Array.from(this.sizes), 0) : null;
  }
}

/** Reads every element, so a file cut anywhere (even in the faces) is reported as truncated. */
function parseAscii(bytes: Uint8Array, header: PlyHeader): PlyContents {
  const text = new TextDecoder('latin1').decode(bytes.subarray(header.dataOffset));
  const tokens = text.split(/\s+/).filter((t) => t.length > 0);
  let at = 0;
  const next = (): number => {
    if (at >= tokens.length) throw new ScanError('truncated', 'PLY data ends early (file truncated)');
    return parseCoordinate(tokens[at++], 'PLY value');
  };
  const reading = new Reading();
  /** Whether the tokens from `from` read as one more row of the vertex element. */
  const moreVertices = (from: number): boolean => {
    const element = header.elements[reading.vertexElement];
    const columns = vertexColumns(element);
    const row = tokens.slice(from, from + element.properties.length).map(Number);
    return row.length === element.properties.length && reading.looksLikeVertex(columns.map((c) => row[c]));
  };
  header.elements.forEach((element, e) => {
    if (element.name === 'vertex' && !reading.positions) {
      const columns = vertexColumns(element);
      const out = new Float32Array(3 * element.count);
      const row = new Float64Array(element.properties.length);
      for (let v = 0; v < element.count; v++) {
        element.properties.forEach((p, k) => {
          if (p.countType !== null) {
            const n = next();
            for (let j = 0; j < n; j++) next();
          } else row[k] = next();
        });
        out[3 * v] = row[columns[0]];
        out[3 * v + 1] = row[columns[1]];
        out[3 * v + 2] = row[columns[2]];
      }
      reading.setVertices(out, e);
      return;
    }
    const corners = element.name === 'face' ? cornerList(element) : -1;
    for (let r = 0; r < element.count; r++) {
      const rowStart = at;
      element.properties.forEach((p, k) => {
        const whole = (value: number): number => {
          if (Number.isInteger(value) && value >= 0) return value;
          if (r === 0 && reading.positions && e === reading.vertexElement + 1 && moreVertices(rowStart)) throw reading.tooFewVertices();
          throw new ScanError('malformed', `PLY ${element.name} ${r + 1}: "${tokens[at - 1]?.slice(0, 30)}" is not a whole number`);
        };
        if (p.countType !== null) {
          const n = whole(next());
          for (let j = 0; j < n; j++) {
            const value = next();
            if (k === corners) reading.corners.push(INTEGER_TYPES.has(p.type) ? whole(value) : value);
          }
          if (k === corners) reading.sizes.push(n);
        } else next();
      });
    }
  });
  if (!reading.positions) throw new ScanError('malformed', 'PLY file has no vertex element');
  if (at < tokens.length) {
    if (reading.vertexElement === header.elements.length - 1 && moreVertices(at)) throw reading.tooFewVertices();
    throw new ScanError('malformed', `PLY: the file holds ${(tokens.length - at).toLocaleString('en-US')} values more than its header lists`);
  }
  return { positions: reading.positions, faces: reading.faces() };
}

function parseBinary(bytes: Uint8Array, header: PlyHeader): PlyContents {
  const little = header.encoding === 'binary_little_endian';
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let offset = header.dataOffset;
  const need = (n: number): void => {
    if (offset + n > bytes.byteLength) throw new ScanError('truncated', 'PLY data ends early (file truncated)');
  };
  const reading = new Reading();
  let vertexRowBytes = 0;
  /** Whether the bytes at `from` read as one more row of the vertex element. */
  const moreVertices = (from: number): boolean => {
    const element = header.elements[reading.vertexElement];
    if (element.properties.some((p) => p.countType !== null) || from + vertexRowBytes > bytes.byteLength) return false;
    const columns = vertexColumns(element);
    const xyz = [0, 0, 0];
    let o = from;
    element.properties.forEach((p, k) => {
      const axis = columns.indexOf(k);
      if (axis >= 0) xyz[axis] = readScalar(view, o, p.type, little);
      o += TYPE_BYTES[p.type];
    });
    return reading.looksLikeVertex(xyz);
  };
  header.elements.forEach((element, e) => {
    const isVertex: boolean = element.name === 'vertex' && reading.positions === null;
    const columns = isVertex ? vertexColumns(element) : null;
    const out: Float32Array | null = isVertex ? new Float32Array(3 * element.count) : null;
    const corners = element.name === 'face' ? cornerList(element) : -1;
    const rowsStart = offset;
    for (let v = 0; v < element.count; v++) {
      for (let k = 0; k < element.properties.length; k++) {
        const p = element.properties[k];
        if (p.countType !== null) {
          need(TYPE_BYTES[p.countType]);
          const n = readScalar(view, offset, p.countType, little);
          offset += TYPE_BYTES[p.countType];
          need(n * TYPE_BYTES[p.type]);
          if (k === corners) {
            const size = TYPE_BYTES[p.type];
            for (let j = 0; j < n; j++) reading.corners.push(readScalar(view, offset + j * size, p.type, little));
            reading.sizes.push(n);
            // A first face whose corners are no vertices, where one more vertex row would fit.
            const first = reading.corners.slice(-n);
            const vertexCount = (reading.positions?.length ?? 0) / 3;
            if (v === 0 && reading.positions && e === reading.vertexElement + 1 && (n < 3 || first.some((c) => c < 0 || c >= vertexCount))
              && moreVertices(rowsStart)) throw reading.tooFewVertices();
          }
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
    if (out) {
      reading.setVertices(out, e);
      vertexRowBytes = element.count > 0 ? (offset - rowsStart) / element.count : 0;
    }
  });
  if (!reading.positions) throw new ScanError('malformed', 'PLY file has no vertex element');
  if (reading.vertexElement === header.elements.length - 1 && vertexRowBytes > 0 && moreVertices(offset)) throw reading.tooFewVertices();
  return { positions: reading.positions, faces: reading.faces() };
}

export function parsePly(bytes: Uint8Array): PlyContents {
  const header = parsePlyHeader(bytes);
  return header.encoding === 'ascii' ? parseAscii(bytes, header) : parseBinary(bytes, header);
}

export function parsePlyPositions(bytes: Uint8Array): Float32Array {
  return parsePly(bytes).positions;
}
