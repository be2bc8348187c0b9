/** Small generated meshes for the post-processing tests: an icosphere (closed, smooth) that
 * stands in for a layer, and deformations of it with known answers. */

export interface TestMesh {
  positions: Float32Array;
  faces: Uint32Array;
}

export function icosphere(subdivisions: number, radius = 1): TestMesh {
  const t = (1 + Math.sqrt(5)) / 2;
  const points: number[][] = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
    [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]].map((p) => {
    const l = Math.hypot(p[0], p[1], p[2]);
    return p.map((c) => c / l);
  });
  let faces = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
    [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]];
  for (let s = 0; s < subdivisions; s++) {
    const cache = new Map<string, number>();
    const middle = (a: number, b: number): number => {
      const key = a < b ? `${a},${b}` : `${b},${a}`;
      let index = cache.get(key);
      if (index === undefined) {
        const p = [0, 1, 2].map((k) => (points[a][k] + points[b][k]) / 2);
        const l = Math.hypot(p[0], p[1], p[2]);
        index = points.push(p.map((c) => c / l)) - 1;
        cache.set(key, index);
      }
      return index;
    };
    faces = faces.flatMap(([a, b, c]) => {
      const ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
      return [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]];
    });
  }
  return { positions: Float32Array.from(points.flatMap((p) => p.map((c) => c * radius))), faces: Uint32Array.from(faces.flat()) };
}

/** The same mesh with each vertex's radius set by `radius(direction)`. */
export function radialShape(unit: TestMesh, radius: (x: number, y: number, z: number) => number): Float32Array {
  const out = new Float32Array(unit.positions.length);
  for (let i = 0; i < out.length; i += 3) {
    const x = unit.positions[i], y = unit.positions[i + 1], z = unit.positions[i + 2];
    const r = radius(x, y, z);
    out[i] = x * r; out[i + 1] = y * r; out[i + 2] = z * r;
  }
  return out;
}

/** A smooth bump of height `height` around direction `axis` (unit), angular width `width`. */
export const bump = (axis: [number, number, number], height: number, width: number) =>
  (x: number, y: number, z: number): number => {
    const cos = x * axis[0] + y * axis[1] + z * axis[2];
    const angle = Math.acos(Math.max(-1, Math.min(1, cos)));
    return angle < width ? height * 0.5 * (1 + Math.cos((Math.PI * angle) / width)) : 0;
  };

/** A flat-topped bump: `height` within angle `width` of `axis`, falling to 0 over `edge` more. */
export const plateau = (axis: [number, number, number], height: number, width: number, edge: number) =>
  (x: number, y: number, z: number): number => {
    const cos = x * axis[0] + y * axis[1] + z * axis[2];
    const angle = Math.acos(Math.max(-1, Math.min(1, cos)));
    if (angle <= width) return height;
    return angle < width + edge ? height * 0.5 * (1 + Math.cos((Math.PI * (angle - width)) / edge)) : 0;
  };
