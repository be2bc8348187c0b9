import { describe, expect, it } from 'vitest';
import { pairsInRegion, symmetrizePairs } from '../../src/postprocess/faceSymmetry';
import { stitchHead } from '../../src/postprocess/headStitch';
import { vertexAdjacency } from '../../src/postprocess/meshTopology';
import { ALL_STEPS, postprocessLayers, REFERENCE_COLLISIONS, resolveCollisions, type PostprocessTopology } from '../../src/postprocess/postprocessLayers';
import { pointsOutside, solidContainment } from '../../src/postprocess/containment';
import { buildCollisionTopology } from '../../src/postprocess/postprocessTopology';
import { laplacianSmoothingStep } from '../../src/postprocess/smoothing';
import { syntheticHeadStitchRegion } from './headStitchFixture';
import { bump, icosphere, radialShape } from './meshFixtures';

const unit = icosphere(3);
const n = unit.positions.length / 3;
const adjacency = vertexAdjacency(unit.faces, n);

/** Mirror partners across x = 0 on the (x-symmetric) icosphere. */
function mirrorPairs(positions: Float32Array): Int32Array {
  const pairs: number[] = [];
  for (let i = 0; i < n; i++) {
    for (let j = i + 1; j < n; j++) {
      if (Math.abs(positions[3 * i] + positions[3 * j]) < 1e-6 && Math.abs(positions[3 * i + 1] - positions[3 * j + 1]) < 1e-6
        && Math.abs(positions[3 * i + 2] - positions[3 * j + 2]) < 1e-6 && Math.abs(positions[3 * i]) > 1e-6) pairs.push(i, j);
    }
  }
  return Int32Array.from(pairs);
}
const pairs = mirrorPairs(unit.positions);

describe('face symmetrization', () => {
  it('keeps a symmetric face exactly fixed', () => {
    expect(pairs.length).toBeGreaterThan(100);
    const symmetric = radialShape(unit, (x, y, z) => 1 + 0.2 * Math.cos(3 * y) + 0.1 * z * z + 0.05 * x * x);
    expect(symmetrizePairs(symmetric, pairs)).toEqual(symmetric);
  });
  it('removes a quarter of the asymmetry from each side', () => {
    const lopsided = radialShape(unit, (x) => 1 + 0.3 * Math.max(0, x));
    const asymmetry = (p: Float32Array): number => {
      let sum = 0;
      for (let k = 0; k < pairs.length; k += 2) {
        const i = 3 * pairs[k], j = 3 * pairs[k + 1];
        sum += Math.hypot(p[i] + p[j], p[i + 1] - p[j + 1], p[i + 2] - p[j + 2]);
      }
      return sum;
    };
    // Both move ¼ towards the other's mirror: the pair's asymmetry halves.
    expect(asymmetry(symmetrizePairs(lopsided, pairs)) / asymmetry(lopsided)).toBeCloseTo(0.5, 5);
  });
});

describe('smoothing', () => {
  it('one explicit step lowers the noise of a noisy sphere', () => {
    const noisy = radialShape(unit, (x, y, z) => 1 + 0.02 * Math.sin(40 * x + 17 * y + 29 * z));
    const roughness = (p: Float32Array): number => {
      let sum = 0;
      for (let v = 0; v < n; v++) sum += Math.abs(Math.hypot(p[3 * v], p[3 * v + 1], p[3 * v + 2]) - 1);
      return sum;
    };
    expect(roughness(laplacianSmoothingStep(noisy, adjacency))).toBeLessThan(0.7 * roughness(noisy));
  });
  it('symmetrizes only the pairs inside the head', () => {
    const head = new Uint8Array(n).map((_, v) => (unit.positions[3 * v + 2] > 0.7 ? 1 : 0));
    const kept = pairsInRegion(pairs, head);
    expect(kept.length).toBeGreaterThan(0);
    expect(kept.length).toBeLessThan(pairs.length);
    for (const v of kept) expect(head[v]).toBe(1);
  });
});

describe('head stitching', () => {
  const head = new Uint8Array(n).map((_, v) => (unit.positions[3 * v + 2] > 0.6 ? 1 : 0));
  const region = syntheticHeadStitchRegion(adjacency, head, 2);
  const scan = radialShape(unit, (x, y, z) => 1 + 0.05 * Math.sin(7 * x) * Math.cos(5 * y) * (z > 0.5 ? 1 : 0));
  it('an unedited body gives the scan back', () => {
    const out = stitchHead(scan, scan, adjacency, region);
    for (let i = 0; i < out.length; i++) expect(out[i]).toBeCloseTo(scan[i], 5);
  });
  it('the head keeps the scan\'s shape and follows the edited neck', () => {
    const shift = 0.03;
    // The edit moves everything up by 3 cm and changes the head's shape (which must be undone).
    const edited = radialShape(unit, (x, y, z) => (z > 0.6 ? 1 + 0.1 * x : 1 + 0.05 * Math.sin(7 * x) * Math.cos(5 * y) * (z > 0.5 ? 1 : 0)));
    for (let v = 0; v < n; v++) edited[3 * v + 2] += shift;
    const out = stitchHead(edited, scan, adjacency, region);
    let worst = 0;
    for (let v = 0; v < n; v++) {
      if (!head[v]) continue;
      const d = Math.hypot(out[3 * v] - scan[3 * v], out[3 * v + 1] - scan[3 * v + 1], out[3 * v + 2] - shift - scan[3 * v + 2]);
      worst = Math.max(worst, d);
    }
    expect(worst).toBeLessThan(1e-4);
    for (let v = 0; v < n; v++) if (region.slot[v] < 0) expect(out[3 * v + 2]).toBe(edited[3 * v + 2]);
  });
});

describe('the whole post-processing', () => {
  it('runs every step and leaves no wrap vertex outside the skin', () => {
    const head = new Uint8Array(n).map((_, v) => (unit.positions[3 * v + 2] > 0.8 ? 1 : 0));
    const topology: PostprocessTopology = { faces: unit.faces, adjacency, facePairs: pairsInRegion(pairs, head), head,
      headRegion: syntheticHeadStitchRegion(adjacency, head, 2), collisionActive: new Uint8Array(n).fill(1), wrapSurfaceFaces: unit.faces };
    const skin = radialShape(unit, () => 0.15);
    const wrap = radialShape(unit, (x, y, z) => 0.14 + bump([1, 0, 0], 0.02, 0.5)(x, y, z));
    const result = postprocessLayers(skin, wrap, topology, ALL_STEPS, 'skin', REFERENCE_COLLISIONS, skin);
    expect(result.pushOut?.initialViolations).toBeGreaterThan(0);
    expect(result.pushOut?.finalViolations).toBe(0);
    expect(Object.keys(result.ms)).toEqual(['symmetrize', 'smooth', 'stitchHead', 'pushOut']);
  });
});

describe('the collision step alone (the model view: skeleton kept)', () => {
  it('pushes the skin out over a wrap that pierces it, leaves the wrap as it was, and moves only skin near the bump', () => {
    const topology = buildCollisionTopology(unit.faces, n, new Uint8Array(n));
    const skin = radialShape(unit, () => 0.15);
    const wrap = radialShape(unit, (x, y, z) => 0.14 + bump([1, 0, 0], 0.02, 0.5)(x, y, z));
    expect(pointsOutside(solidContainment(skin, unit.faces), wrap).length).toBeGreaterThan(0);
    const result = resolveCollisions(skin, wrap, topology, 'wrap', REFERENCE_COLLISIONS);
    expect(result.wrap).toBe(wrap);
    expect(pointsOutside(solidContainment(result.skin, unit.faces), wrap).length).toBe(0);
    expect(result.clearance?.outside).toBe(0);
    // Opposite the bump (x < −0.05) the skin keeps its place.
    for (let v = 0; v < n; v++) {
      if (unit.positions[3 * v] > -0.5) continue;
      for (let a = 0; a < 3; a++) expect(result.skin[3 * v + a]).toBe(skin[3 * v + a]);
    }
  });
});
