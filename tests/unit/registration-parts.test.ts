/** The small parts of raw-scan registration on their own: pairs spread into per-vertex targets,
 * the detail step's smooth offsets on a toy mesh, the non-rigid stage recovering a known bend of one, the pose step recovering a known pose of the
 * bundle's rig from exact pairs, and the refusals by proportion. */
import { describe, expect, it } from 'vitest';
import { detailOffsets, edgeGraph } from '../../src/fit/registration/detailOffsets';
import { DEFAULT_NON_RIGID, nonRigidFit, type PairSkin } from '../../src/fit/registration/nonRigidStage';
import { pairTargets } from '../../src/fit/registration/pairTargets';
import { DEFAULT_POSE_FIT, fitPose, matrixAxisAngle, solveDense } from '../../src/fit/registration/poseFit';
import { RegistrationRefused } from '../../src/fit/registration/registrationTypes';
import { refuseByFit, refuseByProportions, scanProportions } from '../../src/fit/registration/scanRefusal';
import { axisAngleMatrix, restPose } from '../../src/geometry/skinning';
import { boundaryTriangles, pairModelToScan, pairScanToModel, type ModelToScanPairs, type ScanToModelPairs } from '../../src/geometry/correspondences';
import { REFERENCE_CLOSEST_POINTS } from '../../src/geometry/closestPoint';
import { vertexNormals } from '../../src/geometry/normals';
import type { ModelInfo, RigJson } from '../../src/model/bundleTypes';
import { parseRig } from '../../src/model/rig';
import { hasBundleFile, readBundleJson } from './bundleFiles';
import { exampleBody } from './closestPointCases';
import { ball, poseBody, testPose } from './registrationScans';

const counts = { tooFar: 0, badlyOriented: 0, onBoundary: 0 };

/** A flat grid of (size + 1)² vertices, spacing 1 cm, in the z = 0 plane. */
function grid(size: number): { positions: Float32Array; faces: Uint32Array } {
  const positions: number[] = [], faces: number[] = [];
  for (let j = 0; j <= size; j++) for (let i = 0; i <= size; i++) positions.push(0.01 * i, 0.01 * j, 0);
  const at = (i: number, j: number): number => j * (size + 1) + i;
  for (let j = 0; j < size; j++) {
    for (let i = 0; i < size; i++) faces.push(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1));
  }
  return { positions: Float32Array.from(positions), faces: Uint32Array.from(faces) };
}

describe('pairTargets', () => {
  it('takes a model → scan pair as it is and spreads a scan → model pull over its triangle by barycentric weight', () => {
    const posed = Float32Array.of(0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5);
    const faces = Uint32Array.of(0, 1, 2);
    const toScan: ModelToScanPairs = { vertex: Int32Array.of(0), target: Float32Array.of(0, 0, 0.2), kept: 1, ...counts };
    // One scan point 0.1 above the middle of the edge 0–1.
    const toModel: ScanToModelPairs = { scanPoint: Int32Array.of(0), triangle: Int32Array.of(0), barycentric: Float32Array.of(0.5, 0.5, 0),
      kept: 1, ...counts };
    const { targets, weights } = pairTargets(posed, faces, toScan, toModel, Float32Array.of(0.5, 0, 0.1));
    // Vertex 0: its own pair (0, 0, 0.2) and half a pull to (0, 0, 0.1): the mean by weight.
    expect(weights[0]).toBeCloseTo(0.75, 6);
    expect(Array.from(targets.subarray(0, 3)).map((x) => +x.toFixed(6))).toEqual([0, 0, +(0.5 / 1.5 * 0.1 + 1 / 1.5 * 0.2).toFixed(6)]);
    // Vertex 1: half the pull, its target moved by the same 0.1 up.
    expect(weights[1]).toBeCloseTo(0.25, 6);
    expect(Array.from(targets.subarray(3, 6)).map((x) => +x.toFixed(6))).toEqual([1, 0, 0.1]);
    // Vertex 2 has barycentric weight 0, vertex 3 no triangle: no target, their own place.
    expect(weights[2]).toBe(0);
    expect(weights[3]).toBe(0);
    expect(Array.from(targets.subarray(9, 12))).toEqual([5, 5, 5]);
  });

  it('caps the pull of many scan points on one vertex at one point\'s worth', () => {
    const posed = Float32Array.of(0, 0, 0, 1, 0, 0, 0, 1, 0);
    const many = 40;
    const toModel: ScanToModelPairs = {
      scanPoint: Int32Array.from({ length: many }, (_, i) => i), triangle: new Int32Array(many),
      barycentric: Float32Array.from({ length: 3 * many }, (_, i) => (i % 3 === 0 ? 1 : 0)), kept: many, ...counts,
    };
    const scanPoints = Float32Array.from({ length: 3 * many }, (_, i) => (i % 3 === 2 ? 0.01 : 0));
    const { targets, weights } = pairTargets(posed, Uint32Array.of(0, 1, 2),
      { vertex: new Int32Array(0), target: new Float32Array(0), kept: 0, ...counts }, toModel, scanPoints);
    expect(weights[0]).toBeCloseTo(0.5, 6);
    expect(targets[2]).toBeCloseTo(0.01, 6);
  });
});

describe('detailOffsets', () => {
  const { positions, faces } = grid(20);
  const count = positions.length / 3;
  const graph = edgeGraph(faces, count);
  const settings = { smoothness: 2, maxOffsetM: 0.03, maxIterations: 500, tolerance: 1e-6 };

  it('builds the edge graph once per edge', () => {
    // A 20 × 20 grid of split squares: 2·20·21 axis edges and 400 diagonals.
    expect(graph.neighbours.length).toBe(2 * (2 * 20 * 21 + 400));
  });

  it('gives zero offsets where the targets are the skin itself', () => {
    const result = detailOffsets(positions, graph, positions, new Float32Array(count).fill(1), settings);
    expect(Math.max(...Array.from(result.offsets, Math.abs))).toBe(0);
  });

  it('follows a uniform lift and fills a hole with it smoothly', () => {
    const targets = positions.map((x, i) => (i % 3 === 2 ? x + 0.005 : x));
    const weights = new Float32Array(count).fill(1);
    const hole: number[] = [];
    for (let v = 0; v < count; v++) {
      const dx = positions[3 * v] - 0.1, dy = positions[3 * v + 1] - 0.1;
      if (Math.hypot(dx, dy) < 0.05) { weights[v] = 0; hole.push(v); }
    }
    expect(hole.length).toBeGreaterThan(50);
    const { offsets } = detailOffsets(positions, graph, targets, weights, settings);
    for (let v = 0; v < count; v++) {
      expect(offsets[3 * v + 2]).toBeGreaterThan(0.0045);
      expect(offsets[3 * v + 2]).toBeLessThan(0.0051);
      expect(Math.abs(offsets[3 * v])).toBeLessThan(1e-6);
    }
  });

  it('bounds a spike that one stray target would pull', () => {
    const targets = positions.slice();
    const centre = 10 * 21 + 10;
    targets[3 * centre + 2] = 0.5;
    const { offsets, bounded } = detailOffsets(positions, graph, targets, new Float32Array(count).fill(1), settings);
    expect(bounded).toBeGreaterThan(0);
    expect(offsets[3 * centre + 2]).toBeCloseTo(0.03, 6);
  });

  it('follows only the normal part of a residual when given normals', () => {
    const targets = positions.map((x, i) => (i % 3 === 0 ? x + 0.004 : i % 3 === 2 ? x + 0.002 : x));
    const normals = positions.map((_, i) => (i % 3 === 2 ? 1 : 0));
    const { offsets } = detailOffsets(positions, graph, targets, new Float32Array(count).fill(1), settings, normals);
    for (let v = 0; v < count; v++) {
      expect(Math.abs(offsets[3 * v])).toBeLessThan(1e-9);
      expect(offsets[3 * v + 2]).toBeCloseTo(0.002, 4);
    }
  });
});

describe('the non-rigid stage', () => {
  // A flat 30 × 30 cm sheet, and a scan of it bent by a smooth bump and a slow tilt, sampled on a
  // grid of its own (half-centimetre spacing, offset from the sheet's vertices, a little short of
  // its far edges).
  const { positions, faces } = grid(30);
  const count = positions.length / 3;
  const graph = edgeGraph(faces, count);
  const bent = (x: number, y: number): number => 0.012 * Math.exp(-((x - 0.15) ** 2 + (y - 0.15) ** 2) / (2 * 0.06 ** 2)) + 0.02 * (x - 0.15);
  const scanPoints: number[] = [], scanFaces: number[] = [];
  const side = 59;
  for (let j = 0; j <= side; j++) for (let i = 0; i <= side; i++) {
    const x = 0.005 * i + 0.0025, y = 0.005 * j + 0.0025;
    scanPoints.push(x, y, bent(x, y));
  }
  const id = (i: number, j: number): number => j * (side + 1) + i;
  for (let j = 0; j < side; j++) for (let i = 0; i < side; i++) scanFaces.push(id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j), id(i + 1, j + 1), id(i, j + 1));
  const scan = Float32Array.from(scanPoints), scanTriangles = Uint32Array.from(scanFaces);
  /** Each vertex's height off the bent surface, mm: median and largest. */
  const offSurface = (skin: Float32Array): { median: number; max: number } => {
    const off = Float32Array.from({ length: count }, (_, v) => 1000 * Math.abs(skin[3 * v + 2] - bent(skin[3 * v], skin[3 * v + 1]))).sort();
    return { median: off[Math.floor(count / 2)], max: off[count - 1] };
  };

  it('recovers a known smooth bend of a mesh from closest-point pairs', async () => {
    const scanIndex = await REFERENCE_CLOSEST_POINTS.buildTriangleIndex(scan, scanTriangles);
    const pair: PairSkin = async (skin, maxDistanceM) => {
      const rules = { maxDistanceM, maxNormalAngleDeg: 60 };
      const normals = vertexNormals(skin, faces);
      const toScan = pairModelToScan(skin, normals, scanIndex, scan, null, rules, boundaryTriangles(scanTriangles));
      const modelIndex = await REFERENCE_CLOSEST_POINTS.buildTriangleIndex(skin, faces);
      const toModel = pairScanToModel(scan, null, modelIndex, faces, normals, rules);
      return pairTargets(skin, faces, toScan, toModel, scan);
    };
    const before = offSurface(positions);
    const result = await nonRigidFit(positions, faces, graph, pair);
    const after = offSurface(result.skin);
    expect(result.iterations).toBe(DEFAULT_NON_RIGID.iterations);
    // The bend lifts the sheet by up to 15 mm (2.8 mm median); the stage leaves it within 0.2 mm
    // (median; 1.0 mm at most, at the edges) of the scan.
    expect(before.median).toBeGreaterThan(2);
    expect(before.max).toBeGreaterThan(12);
    expect(after.median).toBeLessThan(0.3);
    expect(after.max).toBeLessThan(1.5);
  });

  it('leaves a sheet that already lies on its scan where it is', async () => {
    const flatIndex = await REFERENCE_CLOSEST_POINTS.buildTriangleIndex(positions, faces);
    const still: PairSkin = async (skin, maxDistanceM) => {
      const rules = { maxDistanceM, maxNormalAngleDeg: 60 };
      const toScan = pairModelToScan(skin, vertexNormals(skin, faces), flatIndex, positions, null, rules);
      const none = { scanPoint: new Int32Array(0), triangle: new Int32Array(0), barycentric: new Float32Array(0), kept: 0, ...counts };
      return pairTargets(skin, faces, toScan, none, positions);
    };
    const result = await nonRigidFit(positions, faces, graph, still);
    expect(Math.max(...Array.from(result.displacements, Math.abs))).toBeLessThan(1e-6);
  });
});

describe('the pose step\'s algebra', () => {
  it('turns a rotation matrix back into its axis-angle, near 0 and near π too', () => {
    for (const r of [[0.3, -0.2, 0.5], [1e-9, 0, 0], [0, 0, Math.PI - 1e-6], [2.9, 0.5, -0.3]]) {
      const back = matrixAxisAngle(axisAngleMatrix(r[0], r[1], r[2]));
      const again = axisAngleMatrix(back[0], back[1], back[2]);
      const want = axisAngleMatrix(r[0], r[1], r[2]);
      for (let i = 0; i < 9; i++) expect(again[i]).toBeCloseTo(want[i], 6);
    }
  });

  it('solves a positive definite system and says when one is not', () => {
    const a = Float64Array.of(4, 1, 0, 1, 3, 1, 0, 1, 2);
    const b = Float64Array.of(1, 2, 3);
    expect(solveDense(a, b, 3)).toBe(true);
    const x = Array.from(b);
    expect(4 * x[0] + x[1]).toBeCloseTo(1, 10);
    expect(x[0] + 3 * x[1] + x[2]).toBeCloseTo(2, 10);
    expect(x[1] + 2 * x[2]).toBeCloseTo(3, 10);
    expect(solveDense(Float64Array.of(1, 2, 2, 1), Float64Array.of(1, 1), 2)).toBe(false);
  });
});

const rigPresent = hasBundleFile('female/rig.json') && hasBundleFile('female/model.json');

describe.skipIf(!rigPresent)('the pose step on the bundle\'s rig', () => {
  it('recovers a known pose and move from exact pairs', () => {
    const info = readBundleJson<ModelInfo>('female/model.json');
    const rig = parseRig(readBundleJson<RigJson>('female/rig.json'), 'female/rig.json', { vertexCount: info.vertex_count });
    const rest = exampleBody().positions;
    const rotations = testPose(rig);
    rotations[2] = 0.1; // the body turned by 5.7° about the vertical
    const { posed, joints } = poseBody(rig, rest, rotations);
    const moved = posed.map((x, i) => x + [0.03, -0.02, 0.01][i % 3]);
    const weights = new Float32Array(rest.length / 3).fill(1);
    const result = fitPose(rig, rest, joints, restPose(rig), moved, weights,
      { ...DEFAULT_POSE_FIT, iterations: 6, restPrior: 0, stiffPrior: 0, floorPrior: 0 });
    expect(result.cost).toBeLessThan(1e-6 * result.costBefore);
    for (let i = 0; i < rotations.length; i++) expect(result.pose.rotations[i]).toBeCloseTo(rotations[i], 3);
    result.pose.translation.forEach((t, i) => expect(t).toBeCloseTo([0.03, -0.02, 0.01][i], 4));
  });

  it('keeps each joint within its range and a stiff joint near the rest', () => {
    const info = readBundleJson<ModelInfo>('female/model.json');
    const rig = parseRig(readBundleJson<RigJson>('female/rig.json'), 'female/rig.json', { vertexCount: info.vertex_count });
    const rest = exampleBody().positions;
    const rotations = new Float64Array(3 * rig.parents.length);
    const shoulder = rig.jointNames.indexOf('shoulder.L');
    rotations[3 * shoulder + 1] = -1.2; // 69°, past the range
    const { posed, joints } = poseBody(rig, rest, rotations);
    const weights = new Float32Array(rest.length / 3).fill(1);
    const result = fitPose(rig, rest, joints, restPose(rig), posed, weights, { ...DEFAULT_POSE_FIT, iterations: 8 });
    expect(result.pose.rotations[3 * shoulder + 1]).toBeGreaterThanOrEqual(-Math.PI / 4 - 1e-9);
    expect(result.pose.rotations[3 * shoulder + 1]).toBeLessThan(-0.6);
    const head = rig.jointNames.indexOf('head');
    expect(Math.hypot(...Array.from(result.pose.rotations.subarray(3 * head, 3 * head + 3)))).toBeLessThan(0.05);
  });
});

describe('refusals by proportion and by fit', () => {
  const refusal = (run: () => void): RegistrationRefused => {
    try { run(); } catch (e) { if (e instanceof RegistrationRefused) return e; throw e; }
    throw new Error('not refused');
  };

  it('refuses a ball of a body\'s size, too few points, and a scan taller than anyone, naming the figure', () => {
    const sphere = refusal(() => refuseByProportions(scanProportions(ball(1, 1.7, 20000).points)));
    expect(sphere.reason).toBe('not-a-body');
    expect(sphere.figure?.measure).toBe('depth-to-height');
    expect(sphere.figure?.value).toBeGreaterThan(0.95);
    expect(sphere.message).toMatch(/deep.*tall/);
    const few = refusal(() => refuseByProportions(scanProportions(ball(2, 1.7, 100).points)));
    expect(few.reason).toBe('too-partial');
    expect(few.message).toMatch(/100 points/);
    const tower = new Float32Array(3 * 2000).map((_, i) => (i % 3 === 2 ? (3 * i) / 6000 : 0.1 * Math.sin(i)));
    expect(refusal(() => refuseByProportions(scanProportions(tower))).figure?.measure).toBe('height');
  });

  it('passes a standing body\'s proportions, and leaves a short scan to the fit', () => {
    const body = exampleBody().positions;
    const p = scanProportions(body);
    expect(p.heightM).toBeGreaterThan(1.6);
    expect(() => refuseByProportions(p)).not.toThrow();
    expect(() => refuseByProportions({ ...p, heightM: 0.6, depthM: 0.5 })).not.toThrow();
  });

  it('after the fit: far from any body is not a body; short or thinly covered is too partial', () => {
    const p = scanProportions(exampleBody().positions);
    expect(refusal(() => refuseByFit(p, 40, 0.9)).reason).toBe('not-a-body');
    expect(refusal(() => refuseByFit({ ...p, heightM: 0.7 }, 15, 0.3)).reason).toBe('too-partial');
    expect(refusal(() => refuseByFit({ ...p, heightM: 0.7 }, 40, 0.3)).reason).toBe('not-a-body');
    const thin = refusal(() => refuseByFit(p, 3, 0.4));
    expect(thin.reason).toBe('too-partial');
    expect(thin.figure).toEqual({ measure: 'coverage', value: 0.4, limit: 0.6, unit: 'share' });
    expect(() => refuseByFit(p, 3, 0.9)).not.toThrow();
  });
});
