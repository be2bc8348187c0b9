/** A raw scan from Wavefront OBJ text: `v` lines (colours after xyz ignored) and `f` lines of
 * any topology, polygons split into fans of triangles. Corners may be `v`, `v/vt`, `v//vn` or
 * `v/vt/vn`, negative numbers counting back from the last vertex read. Other lines (normals,
 * texture coordinates, groups, materials, lines, points) are skipped. */
import { parseCoordinate } from '../objParser';
import { ScanError } from '../scanError';
import { GrowableFloat32, GrowableUint32, throttledProgress } from './growable';
import { checkRawScan, checkVertexCount } from './rawChecks';
import { formatCount, MAX_RAW_SCAN_VERTICES, type RawScan, type ReadProgress } from './rawScan';

function cornerIndex(token: string, vertexCount: number, lineNumber: number): number {
  const slash = token.indexOf('/');
  const text = slash < 0 ? token : token.slice(0, slash);
  const index = Number(text);
  if (text.length === 0 || !Number.isInteger(index) || index === 0) {
    throw new ScanError('malformed', `OBJ line ${formatCount(lineNumber)}: face corner "${token.slice(0, 30)}" is not a vertex number`);
  }
  const zeroBased = index < 0 ? vertexCount + index : index - 1;
  if (zeroBased < 0) {
    throw new ScanError('face-index', `OBJ line ${formatCount(lineNumber)}: face corner ${index} counts back past the first vertex`);
  }
  return zeroBased;
}

export function readRawObj(text: string, progress?: ReadProgress): RawScan {
  const positions = new GrowableFloat32();
  const faces = new GrowableUint32();
  const report = throttledProgress(progress, text.length);
  let polygons = 0;
  let lineNumber = 0;
  let start = 0;
  const corners: number[] = [];
  while (start < text.length) {
    let end = text.indexOf('\n', start);
    if (end < 0) end = text.length;
    lineNumber++;
    const line = text.slice(start, end).trim();
    start = end + 1;
    if ((lineNumber & 0xfff) === 0) report(start);
    if (line.length < 2) continue;
    const second = line.charCodeAt(1);
    if (second !== 32 && second !== 9) continue;
    const first = line.charCodeAt(0);
    if (first === 118 /* v */) {
      const fields = line.split(/\s+/);
      if (fields.length < 4) {
        throw new ScanError('malformed', `OBJ line ${formatCount(lineNumber)}: a vertex needs three coordinates, found "${line.slice(0, 60)}"`);
      }
      const where = `OBJ line ${formatCount(lineNumber)}`;
      positions.push3(parseCoordinate(fields[1], where), parseCoordinate(fields[2], where), parseCoordinate(fields[3], where));
      if (positions.length > 3 * MAX_RAW_SCAN_VERTICES) checkVertexCount('the OBJ file', positions.length / 3);
    } else if (first === 102 /* f */) {
      const fields = line.split(/\s+/);
      if (fields.length < 4) {
        throw new ScanError('malformed', `OBJ line ${formatCount(lineNumber)}: a face needs three corners, found "${line.slice(0, 60)}"`);
      }
      const vertexCount = positions.length / 3;
      corners.length = 0;
      for (let k = 1; k < fields.length; k++) corners.push(cornerIndex(fields[k], vertexCount, lineNumber));
      if (corners.length > 3) polygons++;
      for (let k = 1; k + 1 < corners.length; k++) {
        faces.push(corners[0]);
        faces.push(corners[k]);
        faces.push(corners[k + 1]);
      }
    }
  }
  report(text.length);
  const out = positions.toArray();
  const triangles = faces.length > 0 ? faces.toArray() : null;
  checkRawScan('the OBJ file', out, triangles);
  const notes: string[] = [];
  if (polygons > 0) notes.push(`${formatCount(polygons)} polygons with more than three corners were split into triangles`);
  if (!triangles) notes.push('the file lists no faces: read as a point cloud');
  return { positions: out, faces: triangles, sourceFormat: 'obj', notes };
}
