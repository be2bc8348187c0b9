import { describe, expect, it } from 'vitest';
import { vertexNormals } from '../../src/geometry/normals';
import { enclosedVolume, standingHeight } from '../../src/geometry/bodyMetrics';

/** A closed octahedron of "radius" 1 (volume 4/3), outward-facing triangles. */
const octahedron = {
  vertices: new Float32Array([1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1]),
  faces: new Uint32Array([0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5]),
};

describe('vertex normals', () => {
  it('point outward along the axes of an octahedron', () => {
    const normals = vertexNormals(octahedron.vertices, octahedron.faces);
    for (let i = 0; i < 18; i++) expect(normals[i]).toBeCloseTo(octahedron.vertices[i], 6);
  });
});

describe('body metrics', () => {
  it('volume of an octahedron is 4/3 and its height 2', () => {
    expect(enclosedVolume(octahedron.vertices, octahedron.faces)).toBeCloseTo(4 / 3, 6);
    expect(standingHeight(octahedron.vertices)).toBeCloseTo(2, 6);
  });
});
