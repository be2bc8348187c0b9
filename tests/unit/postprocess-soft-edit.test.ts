/** Soft-tissue edits keep the wrap fixed and move the skin (Section 5.2). The figure that
 * matters is wrap vertices outside the skin, and a wrap vertex can pierce a skin triangle
 * while every skin vertex stays outside the wrap: a test of skin vertices alone misses it. */
import { describe, expect, it } from 'vitest';
import { pointsOutside, solidContainment } from '../../src/postprocess/containment';
import { vertexAdjacency } from '../../src/postprocess/meshTopology';
import { postprocessLayers, REFERENCE_COLLISIONS, type PostprocessTopology } from '../../src/postprocess/postprocessLayers';
import { icosphere, radialShape } from './meshFixtures';

const unit = icosphere(3);
const n = unit.positions.length / 3;
const adjacency = vertexAdjacency(unit.faces, n);
const topology: PostprocessTopology = { faces: unit.faces, adjacency, facePairs: new Int32Array(0), head: new Uint8Array(n),
  headRegion: { unknowns: new Int32Array(0), head: new Uint8Array(n), slot: new Int32Array(n).fill(-1), factor: null },
  collisionActive: new Uint8Array(n).fill(1), wrapSurfaceFaces: unit.faces };
const steps = { symmetrize: false, smooth: false, stitchHead: false, pushOut: true };

/** Rotation (Rodrigues) that takes unit vector a to unit vector b, applied to flat points. */
function rotate(points: Float32Array, a: number[], b: number[]): Float32Array {
  const k = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const s = Math.hypot(k[0], k[1], k[2]), c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const u = k.map((v) => v / s);
  const out = new Float32Array(points.length);
  for (let i = 0; i < points.length; i += 3) {
    const p = [points[i], points[i + 1], points[i + 2]];
    const dot = u[0] * p[0] + u[1] * p[1] + u[2] * p[2];
    const cross = [u[1] * p[2] - u[2] * p[1], u[2] * p[0] - u[0] * p[2], u[0] * p[1] - u[1] * p[0]];
    for (let a2 = 0; a2 < 3; a2++) out[i + a2] = p[a2] * c + cross[a2] * s + u[a2] * dot * (1 - c);
  }
  return out;
}

/** A wrap with one sharp spike at vertex `apex`, and a skin rotated so that the spike's axis
 * runs through the middle of a skin triangle (no skin vertex near it). */
function spikeThroughTriangle(apex: number, apexRadius: number): { skin: Float32Array; wrap: Float32Array } {
  const wrap = radialShape(unit, () => 0.14);
  for (let a = 0; a < 3; a++) wrap[3 * apex + a] = unit.positions[3 * apex + a] * apexRadius;
  let face = 0;
  while (![0, 1, 2].some((k) => unit.faces[face + k] === apex)) face += 3;
  const centroid = [0, 1, 2].map((a) => [0, 1, 2].reduce((sum, k) => sum + unit.positions[3 * unit.faces[face + k] + a], 0));
  const length = Math.hypot(centroid[0], centroid[1], centroid[2]);
  const skin = rotate(radialShape(unit, () => 0.15), centroid.map((v) => v / length),
    [0, 1, 2].map((a) => unit.positions[3 * apex + a]));
  return { skin, wrap };
}

describe('soft-tissue edit (wrap fixed, skin moved)', () => {
  it('clears a wrap spike that pierces a skin triangle between its vertices', () => {
    const { skin, wrap } = spikeThroughTriangle(0, 0.158);
    const outsideBefore = pointsOutside(solidContainment(skin, unit.faces), wrap).length;
    // The setup: the spike is out, yet no skin vertex is inside the wrap.
    expect(outsideBefore).toBe(1);
    expect(n - pointsOutside(solidContainment(wrap, unit.faces), skin).length).toBe(0);
    const result = postprocessLayers(skin, wrap, topology, steps, 'wrap', REFERENCE_COLLISIONS);
    expect(result.wrap).toBe(wrap);
    expect(pointsOutside(solidContainment(result.skin, unit.faces), result.wrap).length).toBe(0);
  });

  it('leaves the skin alone when the wrap is well inside it', () => {
    const skin = radialShape(unit, () => 0.15);
    const wrap = radialShape(unit, () => 0.13);
    const result = postprocessLayers(skin, wrap, topology, steps, 'wrap', REFERENCE_COLLISIONS);
    expect(Array.from(result.skin)).toEqual(Array.from(skin));
  });
});
