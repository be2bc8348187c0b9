/** Shared corners from a triangle soup: STL stores each triangle's three corners on their own,
 * so a mesh's connectivity (needed to tell the body from stray pieces) comes back only by
 * merging corners with bit-identical coordinates. An open-addressing hash over the float bits
 * keeps this linear in the corner count. */

export interface WeldedMesh {
  positions: Float32Array;
  faces: Uint32Array;
}

export function weldVertices(corners: Float32Array): WeldedMesh {
  const count = corners.length / 3;
  const bits = new Uint32Array(corners.buffer, corners.byteOffset, corners.length);
  let size = 1;
  while (size < 2 * count) size <<= 1;
  const mask = size - 1;
  const table = new Int32Array(size).fill(-1);
  const faces = new Uint32Array(count);
  const positions = new Float32Array(corners.length);
  const kept = new Uint32Array(positions.buffer);
  let unique = 0;
  for (let c = 0; c < count; c++) {
    const x = bits[3 * c], y = bits[3 * c + 1], z = bits[3 * c + 2];
    let h = (Math.imul(x, 73856093) ^ Math.imul(y, 19349663) ^ Math.imul(z, 83492791)) & mask;
    for (;;) {
      const at = table[h];
      if (at < 0) {
        table[h] = unique;
        positions[3 * unique] = corners[3 * c];
        positions[3 * unique + 1] = corners[3 * c + 1];
        positions[3 * unique + 2] = corners[3 * c + 2];
        faces[c] = unique++;
        break;
      }
      if (kept[3 * at] === x && kept[3 * at + 1] === y && kept[3 * at + 2] === z) {
        faces[c] = at;
        break;
      }
      h = (h + 1) & mask;
    }
  }
  return { positions: positions.slice(0, 3 * unique), faces };
}
