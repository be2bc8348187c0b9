import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { decodeUint16, decodeFloat32 } from '../../src/io/base64';
import { BoneLevels } from '../../src/view/boneLevels';
import { chooseDetail, connectedParts, gatherVertices, reduceMesh } from '../../src/view/meshDetail';
import { renderSettings } from '../../src/view/renderTier';
import { hasBundleFile, readBundleJson } from './bundleFiles';
import { icosphere, type TestMesh } from './meshFixtures';

/** Two spheres of radius 5 cm whose surfaces are `gap` metres apart along x. */
function twoSpheres(gap: number): TestMesh {
  const sphere = icosphere(4, 0.05);
  const n = sphere.positions.length / 3;
  const positions = new Float32Array(2 * sphere.positions.length);
  positions.set(sphere.positions);
  for (let i = 0; i < sphere.positions.length; i += 3) {
    positions[sphere.positions.length + i] = sphere.positions[i] + 0.1 + gap;
    positions[sphere.positions.length + i + 1] = sphere.positions[i + 1];
    positions[sphere.positions.length + i + 2] = sphere.positions[i + 2];
  }
  const faces = new Uint32Array(2 * sphere.faces.length);
  faces.set(sphere.faces);
  for (let i = 0; i < sphere.faces.length; i++) faces[sphere.faces.length + i] = sphere.faces[i] + n;
  return { positions, faces };
}

function triangleKeys(faces: Uint32Array): string[] {
  const keys: string[] = [];
  for (let f = 0; f < faces.length; f += 3) keys.push([faces[f], faces[f + 1], faces[f + 2]].sort((a, b) => a - b).join(','));
  return keys;
}

describe('mesh detail: vertex clustering', () => {
  it('finds the connected parts', () => {
    const { positions, faces } = twoSpheres(0.001);
    const parts = connectedParts(positions.length / 3, faces);
    const n = positions.length / 6;
    expect(new Set(parts.subarray(0, n))).toEqual(new Set([0]));
    expect(new Set(parts.subarray(n))).toEqual(new Set([1]));
  });

  it('keeps a subset of the vertices, with fewer, valid, distinct, outward triangles', () => {
    const { positions, faces } = icosphere(4, 0.05);
    const reduced = reduceMesh(positions, faces, 0.012);
    const vertexCount = positions.length / 3;
    expect(reduced.faces.length).toBeLessThan(faces.length / 4);
    expect(reduced.faces.length).toBeGreaterThan(0);
    expect(new Set(reduced.vertices).size).toBe(reduced.vertices.length);
    for (const v of reduced.vertices) expect(v).toBeLessThan(vertexCount);
    const keys = triangleKeys(reduced.faces);
    expect(new Set(keys).size).toBe(keys.length);
    const p = gatherVertices(positions, reduced.vertices, new Float32Array(3 * reduced.vertices.length));
    let outward = 0;
    for (let f = 0; f < reduced.faces.length; f += 3) {
      const [a, b, c] = [reduced.faces[f], reduced.faces[f + 1], reduced.faces[f + 2]];
      expect(a !== b && b !== c && a !== c).toBe(true);
      const u = [0, 1, 2].map((k) => p[3 * b + k] - p[3 * a + k]);
      const w = [0, 1, 2].map((k) => p[3 * c + k] - p[3 * a + k]);
      const normal = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
      const centroid = [0, 1, 2].map((k) => p[3 * a + k] + p[3 * b + k] + p[3 * c + k]);
      if (normal[0] * centroid[0] + normal[1] * centroid[1] + normal[2] * centroid[2] > 0) outward++;
    }
    expect(outward).toBe(reduced.faces.length / 3);
  });

  it('changes nothing when the cells are finer than the edges', () => {
    const { positions, faces } = icosphere(3, 0.05);
    const reduced = reduceMesh(positions, faces, 1e-5);
    expect(reduced.vertices.length).toBe(positions.length / 3);
    expect(triangleKeys(reduced.faces.map((i) => reduced.vertices[i])).sort()).toEqual(triangleKeys(faces).sort());
  });

  it('never joins two parts that lie within one cell of each other', () => {
    const { positions, faces } = twoSpheres(0.002);
    const parts = connectedParts(positions.length / 3, faces);
    const reduced = reduceMesh(positions, faces, 0.01, parts);
    let both = [false, false];
    for (let f = 0; f < reduced.faces.length; f += 3) {
      const corners = [0, 1, 2].map((k) => parts[reduced.vertices[reduced.faces[f + k]]]);
      expect(new Set(corners).size).toBe(1);
      both = both.map((seen, part) => seen || corners[0] === part);
    }
    expect(both).toEqual([true, true]);
  });

  it('rejects a cell size that is not positive', () => {
    const { positions, faces } = icosphere(1);
    expect(() => reduceMesh(positions, faces, 0)).toThrow(/cell size must be positive/);
    expect(() => reduceMesh(positions, faces, Number.NaN)).toThrow(/cell size must be positive/);
  });

  it.runIf(hasBundleFile('female/skeleton.json'))('thins the bundle\'s bones to a third at 6 mm, no bone joined to another', () => {
    const skeleton = readBundleJson<{ vertices_f32_base64: string; faces_u16_base64: string }>('female/skeleton.json');
    const positions = decodeFloat32(skeleton.vertices_f32_base64);
    const faces = Uint32Array.from(decodeUint16(skeleton.faces_u16_base64));
    const parts = connectedParts(positions.length / 3, faces);
    const reduced = reduceMesh(positions, faces, 0.006, parts);
    expect(reduced.faces.length / faces.length).toBeLessThan(0.34);
    for (let f = 0; f < reduced.faces.length; f += 3) {
      const part = parts[reduced.vertices[reduced.faces[f]]];
      expect(parts[reduced.vertices[reduced.faces[f + 1]]]).toBe(part);
      expect(parts[reduced.vertices[reduced.faces[f + 2]]]).toBe(part);
    }
  });
});

describe('mesh detail: choice of level', () => {
  const cells = renderSettings('software').boneCellSizes;
  const { boneMaxCellPixels } = renderSettings('software');

  it('draws coarse bones in the whole-body view and the full mesh close up', () => {
    // The whole body (1.7 m) fills 0.78 of a 738-pixel-high view at 28°: about 3 mm a pixel.
    expect(chooseDetail(cells, 4.36, 28, 738, boneMaxCellPixels)).toBe(cells.length - 1);
    expect(chooseDetail(cells, 0.8, 28, 738, boneMaxCellPixels)).toBe(0);
    // Twice the pixels (a 4K kiosk panel) halve the metres a pixel: a finer level.
    expect(chooseDetail(cells, 4.36, 28, 1476, boneMaxCellPixels)).toBeLessThan(cells.length - 1);
  });

  it('never draws finer bones farther away', () => {
    fc.assert(fc.property(fc.double({ min: 0.3, max: 10, noNaN: true }), fc.double({ min: 0.3, max: 10, noNaN: true }),
      fc.integer({ min: 100, max: 4000 }), (a, b, pixels) => {
        const [near, far] = a < b ? [a, b] : [b, a];
        return chooseDetail(cells, far, 28, pixels, boneMaxCellPixels) >= chooseDetail(cells, near, 28, pixels, boneMaxCellPixels);
      }));
  });

  it('keeps the full mesh when there is one level only', () => {
    expect(chooseDetail([0], 100, 28, 100, 2.5)).toBe(0);
  });
});

describe('bone levels', () => {
  it('draws each level from the latest bones, and brings a level up to date when it is drawn again', () => {
    const { positions, faces } = icosphere(4, 0.05);
    const levels = new BoneLevels([0, 0.006, 0.012]);
    levels.setTopology(positions.length / 3, faces, positions);
    const coarse = levels.geometry(2);
    expect(levels.triangleCount(2)).toBeLessThan(levels.triangleCount(1));
    expect(levels.triangleCount(1)).toBeLessThan(faces.length / 3);
    const moved = positions.map((v) => 1.5 * v);
    const normals = new Float32Array(positions.length).fill(0.5);
    levels.setVertices(moved, normals);
    const full = levels.geometry(0).getAttribute('position').array as Float32Array;
    expect(Array.from(full)).toEqual(Array.from(moved));
    const again = levels.geometry(2);
    expect(again).toBe(coarse);
    const position = again.getAttribute('position').array as Float32Array;
    const normal = again.getAttribute('normal').array as Float32Array;
    const picked = Array.from(coarse.getAttribute('position').array as Float32Array);
    expect(picked.length).toBeLessThan(moved.length);
    // Every coarse vertex is a moved vertex of the full mesh, with its normal.
    const movedKeys = new Set<string>();
    for (let i = 0; i < moved.length; i += 3) movedKeys.add(`${moved[i]},${moved[i + 1]},${moved[i + 2]}`);
    for (let i = 0; i < position.length; i += 3) expect(movedKeys.has(`${position[i]},${position[i + 1]},${position[i + 2]}`)).toBe(true);
    expect(Array.from(new Set(normal))).toEqual([0.5]);
  });

  it('keeps its own copy of the bones, and names a count that does not fit the skeleton', () => {
    const { positions, faces } = icosphere(2, 0.05);
    const levels = new BoneLevels([0]);
    levels.setTopology(positions.length / 3, faces, positions);
    const moved = positions.map((v) => 2 * v);
    levels.setVertices(moved, new Float32Array(positions.length));
    moved.fill(0);
    expect(Array.from(levels.geometry(0).getAttribute('position').array as Float32Array)).toEqual(Array.from(positions.map((v) => 2 * v)));
    expect(() => levels.setVertices(new Float32Array(9), new Float32Array(9))).toThrow(/3 bone vertices and 3 normals for a skeleton of 162/);
  });

  it('refuses levels that do not start with the full mesh', () => {
    expect(() => new BoneLevels([0.003, 0.006])).toThrow(/level 0 must be the full mesh/);
  });
});
