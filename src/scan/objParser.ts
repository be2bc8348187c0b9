/** Vertex positions and faces from a Wavefront OBJ (ASCII). `v x y z` and `f a b c …` lines
 * matter; normals, texture and other lines are skipped. Vertex colours after xyz
 * (`v x y z r g b`) are allowed and ignored. Faces are kept only to be checked against the
 * template's (a registered scan shares its triangulation): `f 1/2/3 …` corners count by their
 * vertex index, negative indices count back from the last vertex read. */
import { ScanError } from './scanError';
import { ScanFaces } from './scanFaces';

/** A coordinate token as a number: ±inf, ±infinity and nan in any case are read as such (so
 * validation can say which), anything else that is not a number is refused. */
export function parseCoordinate(token: string, where: string): number {
  const value = Number(token);
  if (!Number.isNaN(value)) return value;
  const special = /^([+-]?)(nan|inf|infinity)$/i.exec(token);
  if (!special) throw new ScanError('malformed', `${where}: "${token.slice(0, 30)}" is not a number`);
  if (special[2].toLowerCase() === 'nan') return NaN;
  return special[1] === '-' ? -Infinity : Infinity;
}

export interface ObjContents {
  positions: Float32Array;
  faces: ScanFaces | null;
}

export function parseObj(text: string): ObjContents {
  const values: number[] = [];
  const corners: number[] = [];
  const sizes: number[] = [];
  const lines: number[] = [];
  let lineNumber = 0;
  let start = 0;
  while (start <= text.length) {
    let end = text.indexOf('\n', start);
    if (end < 0) end = text.length;
    lineNumber++;
    const line = text.slice(start, end).trim();
    start = end + 1;
    if (line.length < 2) continue;
    const first = line.charCodeAt(0);
    const second = line.charCodeAt(1);
    if (second !== 32 && second !== 9) continue; // vn, vt, vp, and other keywords
    if (first === 118 /* v */) {
      const fields = line.split(/\s+/);
      if (fields.length < 4) {
        throw new ScanError('malformed', `OBJ line ${lineNumber}: a vertex needs three coordinates, found "${line.slice(0, 60)}"`);
      }
      for (let k = 1; k <= 3; k++) values.push(parseCoordinate(fields[k], `OBJ line ${lineNumber}`));
    } else if (first === 102 /* f */) {
      const fields = line.split(/\s+/);
      if (fields.length < 4) {
        throw new ScanError('malformed', `OBJ line ${lineNumber}: a face needs three corners, found "${line.slice(0, 60)}"`);
      }
      const vertexCount = values.length / 3;
      for (let k = 1; k < fields.length; k++) {
        const token = fields[k].split('/')[0];
        const index = Number(token);
        if (!Number.isInteger(index) || token.length === 0) {
          throw new ScanError('malformed', `OBJ line ${lineNumber}: face corner "${fields[k].slice(0, 30)}" is not a vertex number`);
        }
        // 1-based; 0 stays 0 (no vertex) for the face check to name.
        corners.push(index < 0 ? vertexCount + 1 + index : index);
      }
      sizes.push(fields.length - 1);
      lines.push(lineNumber);
    }
  }
  const faces = sizes.length > 0 ? new ScanFaces(Int32Array.from(corners), Uint32Array.from(sizes), 1, Uint32Array.from(lines)) : null;
  return { positions: Float32Array.from(values), faces };
}

export function parseObjPositions(text: string): Float32Array {
  return parseObj(text).positions;
}
