/** From the bytes of a file to vertex positions and faces: size limit, empty, UTF-16 and
 * binary-garbage checks, format by content (a PLY starts with "ply"), then the OBJ or PLY
 * parser. */
import { parseObj } from './objParser';
import { parsePly } from './plyParser';
import { MAX_SCAN_BYTES, ScanError } from './scanError';
import type { ScanFaces } from './scanFaces';

export type ScanFormat = 'obj' | 'ply';

const startsWithPly = (bytes: Uint8Array): boolean =>
  bytes.length >= 4 && bytes[0] === 0x70 && bytes[1] === 0x6c && bytes[2] === 0x79 && (bytes[3] === 0x0a || bytes[3] === 0x0d);

/** UTF-16 text (as some Windows tools save): a byte-order mark FF FE or FE FF, or NUL in
 * (nearly) every other byte of the start, where ASCII text in UTF-16 keeps its zero high bytes. */
function looksUtf16(bytes: Uint8Array): boolean {
  if (bytes.length >= 2 && ((bytes[0] === 0xff && bytes[1] === 0xfe) || (bytes[0] === 0xfe && bytes[1] === 0xff))) return true;
  const n = Math.min(bytes.length, 64 * 1024) & ~1;
  if (n < 8) return false;
  let evenNul = 0, oddNul = 0;
  for (let i = 0; i < n; i += 2) {
    if (bytes[i] === 0) evenNul++;
    if (bytes[i + 1] === 0) oddNul++;
  }
  const pairs = n / 2;
  return (oddNul > 0.95 * pairs && evenNul < 0.05 * pairs) || (evenNul > 0.95 * pairs && oddNul < 0.05 * pairs);
}

/** An OBJ is text: NUL or many control bytes in its first 64 KB mean it is something else. */
function looksBinary(bytes: Uint8Array): boolean {
  const n = Math.min(bytes.length, 64 * 1024);
  let control = 0;
  for (let i = 0; i < n; i++) {
    const b = bytes[i];
    if (b === 0) return true;
    if (b < 9 || (b > 13 && b < 32)) control++;
  }
  return control > n * 0.01;
}

export function detectScanFormat(name: string, bytes: Uint8Array): ScanFormat {
  if (startsWithPly(bytes)) return 'ply';
  if (looksUtf16(bytes)) throw new ScanError('text-encoding', `${name} is UTF-16 text: save it as UTF-8 (or ASCII) and load it again`);
  if (looksBinary(bytes)) {
    throw new ScanError('binary-garbage', `${name} is a binary file but not a PLY mesh (OBJ files are text)`);
  }
  if (/\.ply$/i.test(name)) throw new ScanError('unknown-format', `${name} does not start with a PLY header`);
  return 'obj';
}

export interface ScanFileContents {
  format: ScanFormat;
  positions: Float32Array;
  /** The faces the file lists (null when it lists none). */
  faces: ScanFaces | null;
}

export function readScanFile(name: string, bytes: Uint8Array): ScanFileContents {
  if (bytes.byteLength > MAX_SCAN_BYTES) {
    const mb = (bytes.byteLength / 1024 / 1024).toFixed(1);
    throw new ScanError('too-large', `${name} is ${mb} MB; scans over 64 MB are refused (a registered scan is about 1 MB)`);
  }
  if (bytes.byteLength === 0) {
    throw new ScanError('empty', `${name} is empty`);
  }
  const format = detectScanFormat(name, bytes);
  const { positions, faces } = format === 'ply' ? parsePly(bytes) : parseObj(new TextDecoder().decode(bytes));
  if (positions.length === 0) throw new ScanError('empty', `${name} contains no vertices`);
  return { format, positions, faces };
}

export function readScanPositions(name: string, bytes: Uint8Array): { format: ScanFormat; positions: Float32Array } {
  const { format, positions } = readScanFile(name, bytes);
  return { format, positions };
}
