/** From a file's name and bytes to a RawScan: the size limit and the empty file first, then
 * the format by content where the content tells (PLY's "ply" line, GLB's magic, a binary
 * STL's size, ASCII STL's "solid", glTF's JSON), else by the file's extension. */
import { ScanError } from '../scanError';
import { MAX_RAW_SCAN_BYTES, type RawScan, type ReadProgress } from './rawScan';
import { isGlb, readRawGlb, readRawGltf } from './readGltf';
import { readRawObj } from './readObj';
import { readRawPly } from './readPly';
import { isBinaryStl, readRawStl } from './readStl';

export type RawScanKind = 'obj' | 'ply' | 'stl' | 'gltf' | 'glb';

const startsWith = (bytes: Uint8Array, text: string): boolean =>
  bytes.length >= text.length && [...text].every((c, i) => bytes[i] === c.charCodeAt(0));

function firstNonBlank(bytes: Uint8Array): number {
  for (let i = 0; i < Math.min(bytes.length, 1024); i++) if (bytes[i] > 32 && bytes[i] !== 0xef && bytes[i] !== 0xbb && bytes[i] !== 0xbf) return bytes[i];
  return -1;
}

export function detectRawScanKind(name: string, bytes: Uint8Array): RawScanKind {
  if (startsWith(bytes, 'ply\n') || startsWith(bytes, 'ply\r')) return 'ply';
  if (isGlb(bytes)) return 'glb';
  if (isBinaryStl(bytes) || startsWith(bytes, 'solid')) return 'stl';
  const extension = /\.([a-z0-9]+)$/i.exec(name)?.[1].toLowerCase() ?? '';
  if (extension === 'gltf' || firstNonBlank(bytes) === 0x7b /* { */) return 'gltf';
  if (extension === 'ply') throw new ScanError('unknown-format', `${name} does not start with a PLY header`);
  if (extension === 'glb') throw new ScanError('unknown-format', `${name} does not start with the GLB header ("glTF")`);
  // Neither ASCII nor of the size its count asks: the binary reader says what is wrong.
  if (extension === 'stl') return 'stl';
  const start = bytes.subarray(0, Math.min(bytes.length, 64 * 1024));
  if (start.includes(0)) throw new ScanError('binary-garbage', `${name} is a binary file of no format read here (OBJ, PLY, STL, glTF, GLB)`);
  return 'obj';
}

export function readRawScan(name: string, bytes: Uint8Array, progress?: ReadProgress): RawScan {
  if (bytes.byteLength > MAX_RAW_SCAN_BYTES) {
    const mb = (bytes.byteLength / 1024 / 1024).toFixed(1);
    throw new ScanError('too-large', `${name} is ${mb} MB; raw scans over ${MAX_RAW_SCAN_BYTES / 1024 / 1024} MB are refused ` +
      '(decimate the scan in the scanner software first)');
  }
  if (bytes.byteLength === 0) throw new ScanError('empty', `${name} is empty`);
  switch (detectRawScanKind(name, bytes)) {
    case 'ply': return readRawPly(bytes, progress);
    case 'glb': return readRawGlb(bytes, progress);
    case 'stl': return readRawStl(bytes, progress);
    case 'gltf': return readRawGltf(new TextDecoder().decode(bytes), progress);
    case 'obj': return readRawObj(new TextDecoder().decode(bytes), progress);
  }
}
