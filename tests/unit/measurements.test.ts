import { describe, expect, it } from 'vitest';
import { decodeFloat32 } from '../../src/io/base64';
import {
  measureBody, parseMeasurementDefinitions, horizontalSection, chainLength,
  type MeasurementDefinitionsJson,
} from '../../src/geometry/measurements';
import { readBundleJson, sexes } from './bundleFiles';

interface TestVectors {
  units: string;
  cases: { name: string; vertex_count: number; skin_f32_base64: string; wrap_f32_base64: string;
    expected: Record<string, number> }[];
}

describe.each(sexes)('measurements of the %s bundle match the shared test vectors', (sex) => {
  const definitions = parseMeasurementDefinitions(
    readBundleJson<MeasurementDefinitionsJson>(`${sex}/measurements.json`));
  const vectors = readBundleJson<TestVectors>(`${sex}/measurement-test-vectors.json`);

  it('has cases for all seven measurements', () => {
    expect(vectors.cases.length).toBeGreaterThan(0);
    expect(definitions.names).toHaveLength(7);
    for (const testCase of vectors.cases) {
      expect(Object.keys(testCase.expected).sort()).toEqual([...definitions.names].sort());
    }
  });

  it.each(vectors.cases.map((c) => [c.name, c] as const))('case %s to 1e-5 m', (_, testCase) => {
    const skin = decodeFloat32(testCase.skin_f32_base64);
    const wrap = decodeFloat32(testCase.wrap_f32_base64);
    expect(skin.length).toBe(testCase.vertex_count * 3);
    const measured = measureBody({ skin, wrap }, definitions);
    for (const name of definitions.names) {
      expect(Math.abs(measured[name] - testCase.expected[name]), name).toBeLessThan(1e-5);
    }
  });
});

describe('measurement primitives', () => {
  it('sections a unit tetrahedron-like strip at half height', () => {
    // Two triangles forming a vertical square of side 1 in the xz plane.
    const points = new Float32Array([0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 1]);
    const faces = new Int32Array([0, 1, 2, 0, 2, 3]);
    const section = horizontalSection(points, faces, 0.5);
    const xs = Array.from(section.filter((_, i) => i % 2 === 0)).sort();
    expect(xs[0]).toBeCloseTo(0);
    expect(xs[xs.length - 1]).toBeCloseTo(1);
  });

  it('measures a chain of ring centroids', () => {
    const points = new Float32Array([0, 0, 0, 0, 0, 2, 3, 0, 0, 3, 0, 2]);
    // rings {0,1} -> centroid (0,0,1); {2,3} -> (3,0,1)
    expect(chainLength(points, [[0, 1], [2, 3]])).toBeCloseTo(3);
  });
});

describe('layered body geometry from one decoder output', () => {
  it('splits skin and wrap rows and measures like measureBody', async () => {
    const { layeredBodyGeometry } = await import('../../src/geometry/layeredBody');
    const definitions = parseMeasurementDefinitions(readBundleJson<MeasurementDefinitionsJson>('female/measurements.json'));
    const testCase = readBundleJson<TestVectors>('female/measurement-test-vectors.json').cases[0];
    const skin = decodeFloat32(testCase.skin_f32_base64);
    const wrap = decodeFloat32(testCase.wrap_f32_base64);
    const decoded = new Float32Array(skin.length * 2);
    decoded.set(skin);
    decoded.set(wrap, skin.length);
    const faces = Uint32Array.from(definitions.triangleSets.trunk);
    const vertexCount = testCase.vertex_count;
    const body = layeredBodyGeometry(decoded, { vertexCount, faces }, definitions);
    expect(body.skin).toEqual(skin);
    expect(body.wrap).toEqual(wrap);
    for (const name of definitions.names) expect(Math.abs(body.measurements[name] - testCase.expected[name])).toBeLessThan(1e-5);
    expect(body.tapes.waist_circumference.hull.length).toBeGreaterThan(16);
    expect(body.heightM).toBeGreaterThan(0);
  });
});
