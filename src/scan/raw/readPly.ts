/** A raw scan from PLY (ascii, binary little or big endian): the `vertex` element's x, y, z
 * (in any column, of any numeric type; other properties skipped) and, when there is one, the
 * `face` element's corner lists (count as uint8, int32, uint32 or any integer type), polygons
 * split into fans. Without faces the file is a point cloud. Every element is read through, so
 * a header whose counts do not match the data is caught: too few rows is a truncated file,
 * leftover data is a header that lists too little. */
import { parseCoordinate } from '../objParser';
import { cornerList, parsePlyHeader, TYPE_BYTES, vertexColumns, type Element, type PlyHeader } from '../plyHeader';
import { ScanError } from '../scanError';
import { GrowableUint32, throttledProgress } from './growable';
import { checkRawScan, checkVertexCount } from './rawChecks';
import { formatCount, type RawScan, type ReadProgress } from './rawScan';

type Reader = (view: DataView, offset: number, little: boolean) => number;
const READERS: Record<string, Reader> = {
  char: (v, o) => v.getInt8(o), int8: (v, o) => v.getInt8(o),
  uchar: (v, o) => v.getUint8(o), uint8: (v, o) => v.getUint8(o),
  short: (v, o, l) => v.getInt16(o, l), int16: (v, o, l) => v.getInt16(o, l),
  ushort: (v, o, l) => v.getUint16(o, l), uint16: (v, o, l) => v.getUint16(o, l),
  int: (v, o, l) => v.getInt32(o, l), int32: (v, o, l) => v.getInt32(o, l),
  uint: (v, o, l) => v.getUint32(o, l), uint32: (v, o, l) => v.getUint32(o, l),
  float: (v, o, l) => v.getFloat32(o, l), float32: (v, o, l) => v.getFloat32(o, l),
  double: (v, o, l) => v.getFloat64(o, l), float64: (v, o, l) => v.getFloat64(o, l),
};

/** Turns one polygon's corners into a fan of triangles. */
class FaceCollector {
  readonly triangles = new GrowableUint32();
  polygons = 0;
  private readonly corners: number[] = [];

  add(corners: readonly number[], row: number): void {
    if (corners.length < 3) {
      throw new ScanError('malformed', `PLY face ${formatCount(row + 1)} has ${corners.length} corners; a face needs three or more`);
    }
    if (corners.length > 3) this.polygons++;
    for (let k = 1; k + 1 < corners.length; k++) {
      this.triangles.push(corners[0]);
      this.triangles.push(corners[k]);
      this.triangles.push(corners[k + 1]);
    }
  }

  scratch(): number[] {
    this.corners.length = 0;
    return this.corners;
  }
}

function wholeCorner(value: number, row: number): number {
  if (!Number.isInteger(value) || value < 0) {
    throw new ScanError('face-index', `PLY face ${formatCount(row + 1)} has the corner ${value}, which is no vertex number`);
  }
  return value;
}

/** What is read of an element: the first vertex element's x, y, z columns into `out`, a face
 * element's corner list (-1: none); everything else is read through and dropped. */
function elementPlan(element: Element, positionsRead: boolean): { columns: [number, number, number] | null;
  out: Float32Array | null; corners: number } {
  const isVertex = element.name === 'vertex' && !positionsRead;
  return { columns: isVertex ? vertexColumns(element) : null, out: isVertex ? new Float32Array(3 * element.count) : null,
    corners: element.name === 'face' ? cornerList(element) : -1 };
}

/** Whitespace-separated tokens of the ASCII body, one at a time, without splitting the whole
 * text into an array (2M vertices would be tens of millions of strings). */
class Tokens {
  private at = 0;
  constructor(private readonly text: string) {}

  get position(): number {
    return this.at;
  }

  next(): number {
    const text = this.text;
    let i = this.at;
    while (i < text.length && text.charCodeAt(i) <= 32) i++;
    if (i >= text.length) throw new ScanError('truncated', 'PLY data ends early: the file holds fewer rows than its header lists (file truncated)');
    let j = i + 1;
    while (j < text.length && text.charCodeAt(j) > 32) j++;
    this.at = j;
    return parseCoordinate(text.slice(i, j), 'PLY value');
  }

  restIsEmpty(): boolean {
    const text = this.text;
    for (let i = this.at; i < text.length; i++) if (text.charCodeAt(i) > 32) return false;
    return true;
  }
}

function readAscii(bytes: Uint8Array, header: PlyHeader, progress?: ReadProgress): { positions: Float32Array; faces: FaceCollector } {
  const text = new TextDecoder('latin1').decode(bytes.subarray(header.dataOffset));
  const tokens = new Tokens(text);
  const report = throttledProgress(progress, text.length);
  const faces = new FaceCollector();
  let positions: Float32Array | null = null;
  for (const element of header.elements) {
    const { columns, out, corners } = elementPlan(element, positions !== null);
    for (let r = 0; r < element.count; r++) {
      if ((r & 0x3fff) === 0) report(tokens.position);
      for (let k = 0; k < element.properties.length; k++) {
        const p = element.properties[k];
        if (p.countType !== null) {
          const n = tokens.next();
          if (!Number.isInteger(n) || n < 0) throw new ScanError('malformed', `PLY ${element.name} ${formatCount(r + 1)}: a list count "${n}" is not a whole number`);
          const list = k === corners ? faces.scratch() : null;
          for (let j = 0; j < n; j++) {
            const value = tokens.next();
            if (list) list.push(wholeCorner(value, r));
          }
          if (list) faces.add(list, r);
          continue;
        }
        const value = tokens.next();
        if (out && columns) {
          const axis = columns.indexOf(k);
          if (axis >= 0) out[3 * r + axis] = value;
        }
      }
    }
    if (out) positions = out;
  }
  if (!tokens.restIsEmpty()) {
    throw new ScanError('malformed', 'PLY: the file holds more values than its header lists (the element counts in the header are too small)');
  }
  report(text.length);
  if (!positions) throw new ScanError('malformed', 'PLY file has no vertex element');
  return { positions, faces };
}

function readBinary(bytes: Uint8Array, header: PlyHeader, progress?: ReadProgress): { positions: Float32Array; faces: FaceCollector } {
  const little = header.encoding === 'binary_little_endian';
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const report = throttledProgress(progress, bytes.byteLength);
  const faces = new FaceCollector();
  let offset = header.dataOffset;
  const truncated = (element: Element, row: number): ScanError => new ScanError('truncated',
    `PLY data ends early: the header lists ${formatCount(element.count)} ${element.name} rows but the file stops in row ` +
    `${formatCount(row + 1)} (file truncated, or the header's counts are too large)`);
  let positions: Float32Array | null = null;
  for (const element of header.elements) {
    const { columns, out, corners } = elementPlan(element, positions !== null);
    const readers = element.properties.map((p) => READERS[p.type]);
    const countReaders = element.properties.map((p) => (p.countType === null ? null : READERS[p.countType]));
    const axisOf = element.properties.map((_, k) => (columns ? columns.indexOf(k) : -1));
    for (let r = 0; r < element.count; r++) {
      if ((r & 0x3fff) === 0) report(offset);
      for (let k = 0; k < element.properties.length; k++) {
        const p = element.properties[k];
        const countReader = countReaders[k];
        if (countReader) {
          const countBytes = TYPE_BYTES[p.countType ?? 'uchar'];
          if (offset + countBytes > bytes.byteLength) throw truncated(element, r);
          const n = countReader(view, offset, little);
          offset += countBytes;
          const size = TYPE_BYTES[p.type];
          if (n < 0) throw new ScanError('malformed', `PLY ${element.name} ${formatCount(r + 1)}: a list count ${n} is negative`);
          if (offset + n * size > bytes.byteLength) throw truncated(element, r);
          if (k === corners) {
            const list = faces.scratch();
            for (let j = 0; j < n; j++) list.push(wholeCorner(readers[k](view, offset + j * size, little), r));
            faces.add(list, r);
          }
          offset += n * size;
          continue;
        }
        const size = TYPE_BYTES[p.type];
        if (offset + size > bytes.byteLength) throw truncated(element, r);
        if (out && axisOf[k] >= 0) out[3 * r + axisOf[k]] = readers[k](view, offset, little);
        offset += size;
      }
    }
    if (out) {
      checkVertexCount('the PLY file', element.count);
      positions = out;
    }
  }
  // Some writers end the file with a newline; anything more is data the header does not list.
  let rest = bytes.byteLength - offset;
  while (rest > 0 && (bytes[offset + rest - 1] === 0x0a || bytes[offset + rest - 1] === 0x0d)) rest--;
  if (rest > 0) {
    throw new ScanError('malformed', `PLY: the file holds ${formatCount(rest)} bytes more than its header lists ` +
      '(the element counts in the header are too small)');
  }
  report(bytes.byteLength);
  if (!positions) throw new ScanError('malformed', 'PLY file has no vertex element');
  return { positions, faces };
}

const FORMATS = {
  ascii: 'ply-ascii',
  binary_little_endian: 'ply-binary-little-endian',
  binary_big_endian: 'ply-binary-big-endian',
} as const;

export function readRawPly(bytes: Uint8Array, progress?: ReadProgress): RawScan {
  const header = parsePlyHeader(bytes);
  const vertices = header.elements.find((e) => e.name === 'vertex');
  if (!vertices) throw new ScanError('malformed', 'PLY file has no vertex element');
  checkVertexCount('the PLY file', vertices.count);
  const { positions, faces } = header.encoding === 'ascii' ? readAscii(bytes, header, progress) : readBinary(bytes, header, progress);
  const triangles = faces.triangles.length > 0 ? faces.triangles.toArray() : null;
  checkRawScan('the PLY file', positions, triangles);
  const notes: string[] = [];
  if (faces.polygons > 0) notes.push(`${formatCount(faces.polygons)} polygons with more than three corners were split into triangles`);
  if (!triangles) notes.push('the file lists no faces: read as a point cloud');
  return { positions, faces: triangles, sourceFormat: FORMATS[header.encoding], notes };
}
