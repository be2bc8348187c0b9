/** From the bytes of a file to vertex positions: size limit, empty and binary-garbage checks,
 * format by content (a PLY starts with "ply"), then the OBJ or PLY parser. */
import { parseObjPositions } from './objParser';
import { parsePlyPositions } from './plyParser';
import { MAX_SCAN_BYTES, ScanError } from './scanError';

export type ScanFormat = 'obj' | 'ply';

const startsWithPly = (bytes: Uint8Array): boolean =>
  bytes.length >= 4 && bytes[0] === 0x70 && bytes[1] === 0x6c && bytes[2] === 0x79 && (bytes[3] === 0x0a || bytes[3] === 0x0d);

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
  if (looksBinary(bytes)) {
    throw new ScanError('binary-garbage', `${name} is a binary file but not a PLY mesh (OBJ files are text)`);
  }
  if (/\.ply$/i.test(name)) throw new ScanError('unknown-format', `${name} does not start with a PLY header`);
  return 'obj';
}

export function readScanPositions(name: string, bytes: Uint8Array): { format: ScanFormat; positions: Float32Array } {
  if (bytes.byteLength > MAX_SCAN_BYTES) {
    const mb = (bytes.byteLength / 1024 / 1024).toFixed(1);
    throw new ScanError('too-large', `${name} is ${mb} MB; scans over 64 MB are refused (a registered scan is about 1 MB)`);
  }
  if (bytes.byteLength === 0) {
    throw new ScanError('empty', `${name} is empty`);
  }
  const format = detectScanFormat(name, bytes);
  const positions = format === 'ply' ? parsePlyPositions(bytes) : parseObjPositions(new TextDecoder().decode(bytes));
  if (positions.length === 0) throw new ScanError('empty', `${name} contains no vertices`);
  return { format, positions };
}
