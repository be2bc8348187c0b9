/** Vertex positions from a Wavefront OBJ (ASCII). Only `v x y z` lines matter: a registered
 * scan shares the template's triangulation, so faces, normals and texture lines are skipped.
 * Vertex colours after xyz (`v x y z r g b`) are allowed and ignored. */
import { ScanError } from './scanError';

export function parseObjPositions(text: string): Float32Array {
  const values: number[] = [];
  let lineNumber = 0;
  let start = 0;
  while (start <= text.length) {
    let end = text.indexOf('\n', start);
    if (end < 0) end = text.length;
    lineNumber++;
    const line = text.slice(start, end).trim();
    start = end + 1;
    if (line.length < 2 || line.charCodeAt(0) !== 118 /* v */) continue;
    const second = line.charCodeAt(1);
    if (second !== 32 && second !== 9) continue; // vn, vt, vp
    const fields = line.split(/\s+/);
    if (fields.length < 4) {
      throw new ScanError('malformed', `OBJ line ${lineNumber}: a vertex needs three coordinates, found "${line.slice(0, 60)}"`);
    }
    for (let k = 1; k <= 3; k++) {
      const value = Number(fields[k]);
      if (Number.isNaN(value) && !/^[+-]?(nan|inf|infinity)$/i.test(fields[k])) {
        throw new ScanError('malformed', `OBJ line ${lineNumber}: "${fields[k].slice(0, 30)}" is not a number`);
      }
      values.push(value);
    }
  }
  return Float32Array.from(values);
}
