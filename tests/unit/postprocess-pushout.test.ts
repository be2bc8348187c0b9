import { describe, expect, it } from 'vitest';
import { vertexAdjacency } from '../../src/postprocess/meshTopology';
import { pushOutReference, PUSH_OUT_DEFAULTS, type PushOutInput } from '../../src/postprocess/pushOut';
import { pointsOutside, solidContainment } from '../../src/postprocess/containment';
import { buildSurfaceGrid, closestSurfacePoint } from '../../src/postprocess/surfaceQuery';
import { bump, icosphere, plateau, radialShape } from './meshFixtures';

const unit = icosphere(4);
const adjacency = vertexAdjacency(unit.faces, unit.positions.length / 3);

/** Signed depth (m) of each free vertex beneath (side +1) or above (side −1) the fixed layer. */
function depths(free: Float32Array, fixed: Float32Array, side: 1 | -1): Float64Array {
  const grid = buildSurfaceGrid(fixed, unit.faces, 0.01, 0.05);
  const out = new Float64Array(free.length / 3);
  const p = { found: false, point: new Float64Array(3), normal: new Float64Array(3), distance: 0 };
  for (let i = 0; i < out.length; i++) {
    closestSurfacePoint(grid, free[3 * i], free[3 * i + 1], free[3 * i + 2], 0.1, p);
    out[i] = p.found ? side * ((p.point[0] - free[3 * i]) * p.normal[0] + (p.point[1] - free[3 * i + 1]) * p.normal[1]
      + (p.point[2] - free[3 * i + 2]) * p.normal[2]) : Infinity;
  }
  return out;
}

const skinRadius = 0.15;
/** `local`: the least share of the vertices 8 mm clear that must not move at all. */
const cases: { name: string; free: Float32Array; fixed: Float32Array; side: 1 | -1; local?: number }[] = [
  { name: 'a wrap bump through the skin (skin fixed)', side: 1,
    fixed: radialShape(unit, () => skinRadius),
    free: radialShape(unit, (x, y, z) => 0.14 + bump([0, 0, 1], 0.02, 0.5)(x, y, z)) },
  { name: 'two wrap bumps, one sharp, on a bumpy skin', side: 1,
    fixed: radialShape(unit, (x, y) => skinRadius + 0.004 * Math.sin(5 * x) * Math.cos(4 * y)),
    free: radialShape(unit, (x, y, z) => 0.142 + bump([1, 0, 0], 0.015, 0.4)(x, y, z) + bump([0, -0.6, -0.8], 0.01, 0.15)(x, y, z)) },
  // Deeper than the closest-point search radius (2 cm): taken as clear before the side came
  // from ray crossings, so the top of a wide protrusion stayed outside the skin.
  { name: 'a wrap plateau 4 cm through the skin, past the search radius (skin fixed)', side: 1, local: 0.85,
    fixed: radialShape(unit, () => skinRadius),
    free: radialShape(unit, (x, y, z) => 0.14 + plateau([0, 1, 0], 0.05, 0.6, 0.12)(x, y, z)) },
  { name: 'a skin plateau dent 4 cm into the wrap, past the search radius (wrap fixed)', side: -1, local: 0.85,
    fixed: radialShape(unit, () => 0.14),
    free: radialShape(unit, (x, y, z) => skinRadius - plateau([-1, 0, 0], 0.05, 0.6, 0.12)(x, y, z)) },
  { name: 'a skin dent into the wrap (wrap fixed, skin free)', side: -1,
    fixed: radialShape(unit, () => 0.14),
    free: radialShape(unit, (x, y, z) => skinRadius - bump([0, 1, 0], 0.02, 0.5)(x, y, z)) },
];

describe('collision push-out (TypeScript reference)', () => {
  it.each(cases)('$name: every free vertex ends on its side, 2.5 mm clear', ({ free, fixed, side, local = 0.9 }) => {
    const before = depths(free, fixed, side);
    expect(Math.min(...before)).toBeLessThan(0);
    const input: PushOutInput = { free, fixed, faces: unit.faces, adjacency, side };
    const { positions, stats } = pushOutReference(input);
    const after = depths(positions, fixed, side);
    // Independently of the push-out's own test: no free vertex on the wrong side of the fixed
    // closed surface (ray crossings, no search radius).
    const solid = solidContainment(fixed, unit.faces);
    const wrongSide = (layer: Float32Array): number => {
      const inside = pointsOutside(solid, layer).length;
      return side > 0 ? inside : layer.length / 3 - inside;
    };
    expect(wrongSide(free)).toBeGreaterThan(0);
    expect(wrongSide(positions)).toBe(0);
    expect(Math.min(...after)).toBeGreaterThan(0);
    expect(Math.min(...after)).toBeGreaterThan(PUSH_OUT_DEFAULTS.marginM - PUSH_OUT_DEFAULTS.toleranceM - 1e-6);
    expect(stats.initialViolations).toBeGreaterThan(0);
    expect(stats.finalViolations).toBe(0);
    expect(stats.projected).toBe(0);
    // Vertices far from the collision do not move.
    let unmovedFar = 0, far = 0;
    for (let i = 0; i < before.length; i++) {
      if (before[i] > 0.008) {
        far++;
        const moved = Math.hypot(positions[3 * i] - free[3 * i], positions[3 * i + 1] - free[3 * i + 1], positions[3 * i + 2] - free[3 * i + 2]);
        if (moved < 1e-4) unmovedFar++;
      }
    }
    expect(unmovedFar / far).toBeGreaterThan(local);
  });

  it('leaves a layer that is already clear untouched', () => {
    const free = radialShape(unit, () => 0.12);
    const { positions, stats } = pushOutReference({ free, fixed: radialShape(unit, () => skinRadius), faces: unit.faces, adjacency, side: 1 });
    expect(stats.initialViolations).toBe(0);
    expect(positions).toEqual(free);
  });
});
