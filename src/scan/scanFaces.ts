/** The faces a scan file lists, checked against the template's. A registered scan's faces are
 * the template's triangles (the fit reads only the vertices), so faces are never used; but a
 * face that names a vertex the file does not have means a broken file, and faces other than
 * the template's mean the file is some other mesh or was re-triangulated, which the user
 * should hear about. */
import { ScanError } from './scanError';

export type FaceComparison = 'same' | 'reversed' | 'different';

export class ScanFaces {
  constructor(
    /** Every face's corners in a row, numbered as the file numbers vertices (from `base`). */
    readonly corners: Int32Array,
    /** Corner count of each face. */
    readonly sizes: Uint32Array,
    /** 1 for OBJ (vertices numbered from 1), 0 for PLY. */
    readonly base: 0 | 1,
    /** The line of each face (OBJ), for messages. */
    readonly lines: Uint32Array | null = null,
  ) {}

  get count(): number {
    return this.sizes.length;
  }

  /** Refuses a face that names a vertex outside the file's `vertexCount` vertices. */
  checkRange(vertexCount: number): void {
    const lo = this.base;
    const hi = vertexCount - 1 + this.base;
    let at = 0;
    for (let f = 0; f < this.sizes.length; f++) {
      for (let k = 0; k < this.sizes[f]; k++, at++) {
        const index = this.corners[at];
        if (index >= lo && index <= hi) continue;
        const where = this.lines ? ` (line ${this.lines[f].toLocaleString('en-US')})` : '';
        throw new ScanError('face-index',
          `face ${(f + 1).toLocaleString('en-US')}${where} refers to vertex ${index.toLocaleString('en-US')}, but the file's ` +
          `vertices are numbered ${lo} to ${hi.toLocaleString('en-US')}: the file is damaged or its faces belong to another mesh`);
      }
    }
  }

  /** Whether the faces are the template's triangles (in any order, each triangle's corners in
   * any rotation), the template's with every triangle's winding reversed, or other faces. */
  compare(templateFaces: Uint32Array, vertexCount: number): FaceComparison {
    if (this.sizes.length !== templateFaces.length / 3 || this.sizes.some((s) => s !== 3)) return 'different';
    const key = (a: number, b: number, c: number): number => {
      // The rotation that starts at the smallest corner keeps the winding.
      if (a < b && a < c) return (a * vertexCount + b) * vertexCount + c;
      if (b < c) return (b * vertexCount + c) * vertexCount + a;
      return (c * vertexCount + a) * vertexCount + b;
    };
    const template = new Float64Array(this.sizes.length);
    for (let f = 0; f < template.length; f++) template[f] = key(templateFaces[3 * f], templateFaces[3 * f + 1], templateFaces[3 * f + 2]);
    template.sort();
    const base = this.base;
    const keys = (reversed: boolean): Float64Array => {
      const out = new Float64Array(this.sizes.length);
      for (let f = 0; f < out.length; f++) {
        const a = this.corners[3 * f] - base, b = this.corners[3 * f + 1] - base, c = this.corners[3 * f + 2] - base;
        out[f] = reversed ? key(a, c, b) : key(a, b, c);
      }
      return out.sort();
    };
    const equal = (a: Float64Array): boolean => a.every((v, i) => v === template[i]);
    if (equal(keys(false))) return 'same';
    return equal(keys(true)) ? 'reversed' : 'different';
  }
}
