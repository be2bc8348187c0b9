import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { describe, expect, it } from 'vitest';
import { REFERENCE_CLOSEST_POINTS } from '../../src/geometry/closestPoint';
import { boundaryTriangles, pairModelToScan, pairScanToModel, type RejectionRules } from '../../src/geometry/correspondences';
import { vertexNormals } from '../../src/geometry/normals';
import { exampleBody } from './closestPointCases';

const RULES: RejectionRules = { maxDistanceM: 0.02, maxNormalAngleDeg: 45 };

/** Region E of the template (head, hands, feet): the example body has the template's topology.
 * Its fine geometry (fingers, ears, lips) turns the normal by more than 45° within a triangle,
 * so about a third of its vertices find no pair at that angle even on an exact copy; the body
 * outside E is what the checks below hold to. */
function regionE(): Uint8Array {
  const topology = JSON.parse(readFileSync(resolve(__dirname, '../../public/models/female/topology.json'), 'utf8')) as { e_mask_u8_base64: string };
  return new Uint8Array(Buffer.from(topology.e_mask_u8_base64, 'base64'));
}

/** The example body as the model, and a "scan" of it: 3 mm larger along the normals, the soles
 * cut away (a hole, as scanners leave under the feet), and a floor of stray points below. */
function modelAndScan() {
  const model = exampleBody();
  const normals = vertexNormals(model.positions, model.faces);
  const scanPositions = model.positions.map((x, i) => x + 0.003 * normals[i]);
  let lowest = Infinity;
  for (let i = 2; i < scanPositions.length; i += 3) lowest = Math.min(lowest, scanPositions[i]);
  const keptFaces: number[] = [];
  for (let f = 0; f < model.faces.length; f += 3) {
    const corners = [model.faces[f], model.faces[f + 1], model.faces[f + 2]];
    if (corners.every((v) => scanPositions[3 * v + 2] < lowest + 0.015)) continue;
    keptFaces.push(...corners);
  }
  const floor = new Float32Array(3 * 400);
  for (let i = 0; i < 400; i++) {
    floor[3 * i] = -0.5 + (i % 20) / 20;
    floor[3 * i + 1] = -0.5 + Math.floor(i / 20) / 20;
    floor[3 * i + 2] = lowest - 0.1;
  }
  return { model, normals, scanPositions, scanFaces: Uint32Array.from(keptFaces), floor, lowest };
}

describe('closest-point correspondences with rejection', () => {
  it('model to scan: the soles over the hole are dropped, the rest pair with the scan 3 mm out', async () => {
    const { model, normals, scanPositions, scanFaces, lowest } = modelAndScan();
    const scan = await REFERENCE_CLOSEST_POINTS.buildTriangleIndex(scanPositions, scanFaces);
    const rim = boundaryTriangles(scanFaces);
    expect(boundaryTriangles(model.faces).some((b) => b === 1)).toBe(false); // the model is closed
    expect(rim.some((b) => b === 1)).toBe(true);
    const pairs = pairModelToScan(model.positions, normals, scan, scanPositions, null, RULES, rim);
    const vertexCount = model.positions.length / 3;
    expect(pairs.kept + pairs.tooFar + pairs.badlyOriented + pairs.onBoundary).toBe(vertexCount);
    expect(pairs.onBoundary).toBeGreaterThan(0);
    const kept = new Set(pairs.vertex);
    let modelLowest = Infinity;
    for (let i = 2; i < model.positions.length; i += 3) modelLowest = Math.min(modelLowest, model.positions[i]);
    let soles = 0, solesKept = 0;
    for (let v = 0; v < vertexCount; v++) {
      // The flat of the sole: low and facing the floor (its rim, curving up, may pair with the foot's side).
      if (model.positions[3 * v + 2] < modelLowest + 0.005 && Math.abs(normals[3 * v + 2]) > 0.9) {
        soles++;
        if (kept.has(v)) solesKept++;
      }
    }
    expect(soles).toBeGreaterThan(20);
    expect(solesKept).toBe(0);
    expect(lowest).toBeLessThan(modelLowest);
    const e = regionE();
    let outside = 0, outsideKept = 0;
    for (let v = 0; v < vertexCount; v++) {
      if (e[v]) continue;
      outside++;
      if (kept.has(v)) outsideKept++;
    }
    expect(outsideKept / outside).toBeGreaterThan(0.98);
    let far = 0;
    for (let k = 0; k < pairs.kept; k++) {
      const v = pairs.vertex[k];
      const d = Math.hypot(...[0, 1, 2].map((c) => pairs.target[3 * k + c] - model.positions[3 * v + c]));
      if (d > 0.0035) far++;
    }
    // Where the body is curved the closest scan point is a little off the normal, never farther than 3 mm straight out.
    expect(far / pairs.kept).toBeLessThan(0.02);
  });

  it('scan to model: the floor is dropped, every point of the body is kept', async () => {
    const { model, normals, scanPositions, floor } = modelAndScan();
    const modelIndex = await REFERENCE_CLOSEST_POINTS.buildTriangleIndex(model.positions, model.faces);
    const points = new Float32Array(scanPositions.length + floor.length);
    points.set(scanPositions);
    points.set(floor, scanPositions.length);
    const bodyPoints = scanPositions.length / 3;
    const pairs = pairScanToModel(points, null, modelIndex, model.faces, normals, RULES);
    expect(pairs.tooFar).toBe(400);
    expect(pairs.kept).toBe(bodyPoints);
    expect(Math.max(...pairs.scanPoint)).toBe(bodyPoints - 1);
    for (let k = 0; k < pairs.kept; k += 97) {
      const w = pairs.barycentric.subarray(3 * k, 3 * k + 3);
      expect(w[0] + w[1] + w[2]).toBeCloseTo(1, 5);
      w.forEach((x) => expect(x).toBeGreaterThanOrEqual(-1e-6));
    }
  });

  it('triangles wound the other way count alike, unless the scan is said to be oriented', async () => {
    const { model, normals, scanPositions, scanFaces } = modelAndScan();
    const reversed = scanFaces.slice();
    for (let f = 0; f < reversed.length; f += 3) [reversed[f + 1], reversed[f + 2]] = [reversed[f + 2], reversed[f + 1]];
    const index = await REFERENCE_CLOSEST_POINTS.buildTriangleIndex(scanPositions, reversed);
    const same = await REFERENCE_CLOSEST_POINTS.buildTriangleIndex(scanPositions, scanFaces);
    const either = pairModelToScan(model.positions, normals, index, scanPositions, null, RULES);
    const expected = pairModelToScan(model.positions, normals, same, scanPositions, null, RULES);
    // The same pairs but where a reversed corner order rounds a near-tie between triangles the other way.
    expect(Math.abs(either.kept - expected.kept)).toBeLessThan(0.002 * expected.kept);
    const oriented = pairModelToScan(model.positions, normals, index, scanPositions, null, { ...RULES, orientedScan: true });
    const e = regionE();
    const outside = (pairs: { vertex: Int32Array }) => pairs.vertex.filter((v) => !e[v]).length;
    expect(outside(oriented)).toBeLessThan(0.02 * outside(expected));
    expect(oriented.kept).toBeLessThan(0.1 * expected.kept);
  });

  it('a point cloud pairs with its nearest points; its normals, when given, are tested too', async () => {
    const { model, normals, scanPositions } = modelAndScan();
    const cloud = await REFERENCE_CLOSEST_POINTS.buildPointIndex(scanPositions);
    const bare = pairModelToScan(model.positions, normals, cloud, scanPositions, null, RULES);
    expect(bare.badlyOriented).toBe(0);
    expect(bare.kept).toBe(model.positions.length / 3);
    const flipped = normals.map((x) => -x);
    const against = pairModelToScan(model.positions, normals, cloud, scanPositions, flipped, { ...RULES, orientedScan: true });
    // Facing away everywhere; a few vertices whose nearest point is another vertex (between
    // fingers, across a lip) still find one whose flipped normal agrees.
    expect(against.kept).toBeLessThan(0.02 * model.positions.length / 3);
    expect(against.kept + against.badlyOriented).toBe(model.positions.length / 3);
  });

  it('refuses rules that make no sense, and a model side that is not a surface', async () => {
    const { model, normals, scanPositions } = modelAndScan();
    const cloud = await REFERENCE_CLOSEST_POINTS.buildPointIndex(scanPositions);
    expect(() => pairModelToScan(model.positions, normals, cloud, scanPositions, null, { maxDistanceM: 0, maxNormalAngleDeg: 45 }))
      .toThrow(/largest pair distance/);
    expect(() => pairModelToScan(model.positions, normals, cloud, scanPositions, null, { maxDistanceM: 0.01, maxNormalAngleDeg: 200 }))
      .toThrow(/0–180/);
    expect(() => pairScanToModel(scanPositions, null, cloud, model.faces, normals, RULES)).toThrow(/triangles/);
  });
});
