/** A raw scan from STL, binary or ASCII. Binary: an 80-byte header, a triangle count and 50
 * bytes per triangle; it is told from ASCII by its size matching that count (binary files
 * whose header starts with "solid" exist). Corners with identical coordinates are merged
 * into shared vertices (weldVertices.ts). */
import { parseCoordinate } from '../objParser';
import { ScanError } from '../scanError';
import { GrowableFloat32, throttledProgress } from './growable';
import { checkFinite, checkRawScan } from './rawChecks';
import { formatCount, MAX_RAW_SCAN_VERTICES, type RawScan, type ReadProgress } from './rawScan';
import { weldVertices } from './weldVertices';

const startsWithSolid = (bytes: Uint8Array): boolean =>
  bytes.length >= 5 && new TextDecoder('latin1').decode(bytes.subarray(0, 5)).toLowerCase() === 'solid';

/** Whether the bytes are a binary STL: the size is exactly what the header's count asks. */
export function isBinaryStl(bytes: Uint8Array): boolean {
  if (bytes.length < 84) return false;
  const count = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength).getUint32(80, true);
  return bytes.length === 84 + 50 * count;
}

export function looksLikeStl(bytes: Uint8Array): boolean {
  return startsWithSolid(bytes) || isBinaryStl(bytes);
}

/** A closed mesh has about twice as many triangles as vertices: past that, the welded scan
 * would be over the vertex limit too, and the corners alone would not fit in memory. */
const MAX_TRIANGLES = 2 * MAX_RAW_SCAN_VERTICES;

function checkTriangleCount(count: number): void {
  if (count > MAX_TRIANGLES) {
    throw new ScanError('too-large', `the STL file has ${formatCount(count)} triangles; scans over ${formatCount(MAX_TRIANGLES)} triangles ` +
      `(about ${formatCount(MAX_RAW_SCAN_VERTICES)} vertices) are refused (decimate the scan in the scanner software first)`);
  }
}

function finish(corners: Float32Array, sourceFormat: 'stl-binary' | 'stl-ascii', notes: string[]): RawScan {
  checkFinite('the STL file', corners);
  const { positions, faces } = weldVertices(corners);
  checkRawScan('the STL file', positions, faces);
  notes.push(`${formatCount(corners.length / 3)} triangle corners merged into ${formatCount(positions.length / 3)} shared vertices`);
  return { positions, faces, sourceFormat, notes };
}

function readBinary(bytes: Uint8Array, progress?: ReadProgress): RawScan {
  if (bytes.length < 84) throw new ScanError('truncated', `the STL file is ${bytes.length} bytes, shorter than the 84-byte binary STL header (file truncated)`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const count = view.getUint32(80, true);
  checkTriangleCount(count);
  const expected = 84 + 50 * count;
  if (bytes.length < expected) {
    const held = Math.floor((bytes.length - 84) / 50);
    throw new ScanError('truncated', `the binary STL file lists ${formatCount(count)} triangles but holds only ${formatCount(held)} ` +
      '(file truncated, or the count is wrong)');
  }
  if (bytes.length > expected) {
    throw new ScanError('malformed', `the binary STL file lists ${formatCount(count)} triangles but holds ${formatCount(bytes.length - expected)} ` +
      'bytes more than they take (the count in the header is wrong)');
  }
  if (count === 0) throw new ScanError('empty', 'the STL file contains no triangles');
  const corners = new Float32Array(9 * count);
  const report = throttledProgress(progress, count);
  for (let t = 0; t < count; t++) {
    if ((t & 0x3fff) === 0) report(t);
    const at = 84 + 50 * t + 12;
    for (let k = 0; k < 9; k++) corners[9 * t + k] = view.getFloat32(at + 4 * k, true);
  }
  report(count);
  return finish(corners, 'stl-binary', []);
}

function readAscii(bytes: Uint8Array, progress?: ReadProgress): RawScan {
  const text = new TextDecoder('latin1').decode(bytes);
  const corners = new GrowableFloat32();
  const report = throttledProgress(progress, text.length);
  const notes: string[] = [];
  let polygons = 0;
  let loop: number[] = [];
  let inLoop = false;
  let lineNumber = 0;
  let start = 0;
  let sawEnd = false;
  while (start < text.length) {
    let end = text.indexOf('\n', start);
    if (end < 0) end = text.length;
    lineNumber++;
    const line = text.slice(start, end).trim();
    start = end + 1;
    if ((lineNumber & 0xfff) === 0) report(start);
    if (line.length === 0) continue;
    const fields = line.split(/\s+/);
    const keyword = fields[0].toLowerCase();
    const where = `STL line ${formatCount(lineNumber)}`;
    if (keyword === 'outer') {
      inLoop = true;
      loop = [];
    } else if (keyword === 'vertex') {
      if (!inLoop) throw new ScanError('malformed', `${where}: a vertex outside an "outer loop"`);
      if (fields.length < 4) throw new ScanError('malformed', `${where}: a vertex needs three coordinates, found "${line.slice(0, 60)}"`);
      loop.push(parseCoordinate(fields[1], where), parseCoordinate(fields[2], where), parseCoordinate(fields[3], where));
    } else if (keyword === 'endloop') {
      const n = loop.length / 3;
      if (n < 3) throw new ScanError('malformed', `${where}: a facet with ${n} vertices; a facet needs three`);
      if (n > 3) polygons++;
      for (let k = 1; k + 1 < n; k++) {
        corners.push3(loop[0], loop[1], loop[2]);
        corners.push3(loop[3 * k], loop[3 * k + 1], loop[3 * k + 2]);
        corners.push3(loop[3 * k + 3], loop[3 * k + 4], loop[3 * k + 5]);
      }
      checkTriangleCount(corners.length / 9);
      inLoop = false;
    } else if (keyword === 'endsolid') {
      sawEnd = true;
    }
  }
  if (inLoop) throw new ScanError('truncated', 'the ASCII STL file ends inside a facet (file truncated)');
  if (corners.length === 0) throw new ScanError('empty', 'the STL file contains no triangles');
  if (!sawEnd) notes.push('the file has no "endsolid" line: it may be cut short');
  if (polygons > 0) notes.push(`${formatCount(polygons)} facets with more than three vertices were split into triangles`);
  report(text.length);
  return finish(corners.toArray(), 'stl-ascii', notes);
}

/** A binary file may begin with "solid" too; it is ASCII only if it is not binary-sized and
 * holds no NUL byte in its start. */
export function readRawStl(bytes: Uint8Array, progress?: ReadProgress): RawScan {
  if (isBinaryStl(bytes)) return readBinary(bytes, progress);
  if (startsWithSolid(bytes) && !bytes.subarray(0, Math.min(bytes.length, 4096)).includes(0)) return readAscii(bytes, progress);
  return readBinary(bytes, progress);
}
