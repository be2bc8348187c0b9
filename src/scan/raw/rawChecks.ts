/** The checks every reader ends with: some vertices, not too many, finite coordinates, faces
 * that name vertices the file has. Each failure names the problem. */
import { ScanError } from '../scanError';
import { formatCount, MAX_RAW_SCAN_VERTICES } from './rawScan';

export function checkVertexCount(what: string, count: number): void {
  if (count === 0) throw new ScanError('empty', `${what} contains no vertices`);
  if (count > MAX_RAW_SCAN_VERTICES) {
    throw new ScanError('too-large', `${what} has ${formatCount(count)} vertices; scans over ${formatCount(MAX_RAW_SCAN_VERTICES)} ` +
      'vertices are refused (decimate the scan in the scanner software first)');
  }
}

export function checkFinite(what: string, positions: Float32Array): void {
  for (let i = 0; i < positions.length; i++) {
    if (!Number.isFinite(positions[i])) {
      const vertex = Math.floor(i / 3) + 1;
      throw new ScanError('non-finite', `${what}: vertex ${formatCount(vertex)} has a coordinate that is ${positions[i]} ` +
        '(not a finite number): the file is damaged');
    }
  }
}

export function checkFaces(what: string, faces: Uint32Array | null, vertexCount: number): void {
  if (!faces) return;
  for (let i = 0; i < faces.length; i++) {
    if (faces[i] >= vertexCount) {
      throw new ScanError('face-index', `${what}: triangle ${formatCount(Math.floor(i / 3) + 1)} refers to vertex ` +
        `${formatCount(faces[i] + 1)}, but the file has ${formatCount(vertexCount)} vertices: the file is damaged`);
    }
  }
}

export function checkRawScan(what: string, positions: Float32Array, faces: Uint32Array | null): void {
  checkVertexCount(what, positions.length / 3);
  checkFinite(what, positions);
  checkFaces(what, faces, positions.length / 3);
}
