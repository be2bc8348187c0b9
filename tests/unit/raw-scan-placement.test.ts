import { standingHeight } from '../../src/geometry/bodyMetrics';
import { beforeAll, describe, expect, it } from 'vitest';
import { applyPlacement, placeRawScan, type ScanPlacement } from '../../src/scan/raw/placement';
import { IDENTITY, loadBody, makeCase, MIRROR_X, multiply3, subdivide, Y_UP, Z_DOWN, type Body, type CaseOptions, type RawCase } from './rawScanPlacementCases';

/** The angle of the rotation taking the placement's frame to the truth's, in degrees. */
function angleBetween(placement: ScanPlacement, raw: RawCase): number {
  const t = placement.transform;
  const flip = t.mirrored ? MIRROR_X : IDENTITY;
  const estimated = multiply3(t.rotation, flip).map((v) => v * t.scale);
  // estimated · linear should be the identity (or the left-right flip for a mirrored file
  // placed as its mirror image, which for a body of two like sides is the same surface).
  let product = multiply3(estimated, raw.linear);
  const det = product[0] * (product[4] * product[8] - product[5] * product[7]) - product[1] * (product[3] * product[8] - product[5] * product[6])
    + product[2] * (product[3] * product[7] - product[4] * product[6]);
  if (det < 0) product = multiply3(product, MIRROR_X);
  const trace = product[0] + product[4] + product[8];
  return (Math.acos(Math.min(1, Math.max(-1, (trace - 1) / 2))) * 180) / Math.PI;
}

let body: Body;
let reference: { centre: Float64Array; placement: ScanPlacement };

/** Where the body's centroid lands against where the clean body's own placement puts it. */
function centreError(placement: ScanPlacement, raw: RawCase): number {
  const c = new Float64Array(3);
  let n = 0;
  for (let i = 0; i < raw.bodyIndex.length; i++) {
    if (raw.bodyIndex[i] < 0) continue;
    for (let k = 0; k < 3; k++) c[k] += raw.positions[3 * raw.bodyIndex[i] + k];
    n++;
  }
  const rawCentre = Float32Array.from(c, (v) => v / n);
  const truthCentre = new Float64Array(3);
  for (let i = 0; i < raw.bodyIndex.length; i++) {
    if (raw.bodyIndex[i] < 0) continue;
    for (let k = 0; k < 3; k++) truthCentre[k] += body.positions[3 * i + k] / n;
  }
  const placed = applyPlacement(placement.transform, rawCentre);
  const target = applyPlacement(reference.placement.transform, Float32Array.from(truthCentre));
  // For a mirrored file the sides swap: the target's x is mirrored about the body's middle.
  if (raw.mirrored) target[0] = -target[0];
  return Math.hypot(placed[0] - target[0], placed[1] - target[1], placed[2] - target[2]);
}

beforeAll(() => {
  body = loadBody();
  const placement = placeRawScan(body);
  reference = { centre: new Float64Array(3), placement };
});

const CASES: [string, CaseOptions][] = [
  ['z-up, metres', {}],
  ['Y-up, metres', { axes: Y_UP }],
  ['Y-up, millimetres', { axes: Y_UP, unitsPerMeter: 1000, offset: [120, -40, 800] }],
  ['Y-up, centimetres', { axes: Y_UP, unitsPerMeter: 100 }],
  ['z-up, inches, offset', { unitsPerMeter: 1 / 0.0254, offset: [20, 5, -3] }],
  ['upside down, centimetres', { axes: Z_DOWN, unitsPerMeter: 100 }],
  ...[90, 180, 270, 33, 141, 299.5].map((turn): [string, CaseOptions] => [`turned ${turn}°, Y-up, mm`, { turnDegrees: turn, axes: Y_UP, unitsPerMeter: 1000 }]),
  ['mirrored, Y-up', { mirror: true, axes: Y_UP }],
  ['mirrored, turned 200°, cm', { mirror: true, turnDegrees: 200, unitsPerMeter: 100 }],
  ['1 % strays and a floor, Y-up, mm', { strays: true, floor: true, axes: Y_UP, unitsPerMeter: 1000 }],
  ['strays and floor, turned 75°, cm', { strays: true, floor: true, turnDegrees: 75, unitsPerMeter: 100 }],
  ['oblique turn, metres', { tilt: { axis: [1, 2, 0.5], degrees: 70 } }],
  ['point cloud of 40 %, Y-up, turned 120°, mm', { pointCloud: 0.4, turnDegrees: 120, axes: Y_UP, unitsPerMeter: 1000 }],
  ['point cloud of 60 % with strays and a floor, turned 250°, cm', { pointCloud: 0.6, strays: true, floor: true, turnDegrees: 250, unitsPerMeter: 100 }],
  ['point cloud, mirrored, oblique', { pointCloud: 0.5, mirror: true, tilt: { axis: [-1, 0.3, 2], degrees: 130 } }],
  ['3 mm noise, holes at the head and soles, Y-up, mm', { noise: 0.003, holes: true, axes: Y_UP, unitsPerMeter: 1000, turnDegrees: 10 }],
  ['a 70 cm turntable, strays and a detached piece, cm', { turntable: 0.7, strays: true, fragment: true, turnDegrees: 215, unitsPerMeter: 100 }],
  ['noisy point cloud with holes, a turntable and strays, oblique', { pointCloud: 0.5, noise: 0.002, holes: true, turntable: 0.8, strays: true, tilt: { axis: [0.2, 1, -0.4], degrees: 95 } }],
];

describe('raw scan placement', () => {
  it('places the clean body with its feet at z = 0, centred, unturned', () => {
    const p = reference.placement;
    expect(angleBetween(p, makeCase('clean', body, {}))).toBeLessThan(10);
    let zMin = Infinity, xLo = Infinity, xHi = -Infinity;
    for (let i = 0; i < p.points.length; i += 3) {
      zMin = Math.min(zMin, p.points[i + 2]);
      xLo = Math.min(xLo, p.points[i]);
      xHi = Math.max(xHi, p.points[i]);
    }
    expect(Math.abs(zMin)).toBeLessThan(0.005);
    expect(Math.abs(xLo + xHi) / 2).toBeLessThan(0.02);
    expect(Math.abs(p.heightM - standingHeight(body.positions))).toBeLessThan(0.02);
  });

  it.each(CASES)('%s: within 2 cm and 10° of the truth', (name, options) => {
    const raw = makeCase(name, body, options, name.length);
    const placement = placeRawScan(raw);
    const angle = angleBetween(placement, raw);
    const offset = centreError(placement, raw);
    const summary = `${name}: ${angle.toFixed(1)}°, ${(offset * 100).toFixed(1)} cm; ` +
      Object.values(placement.decisions).map((d) => d.note).join('; ');
    expect(placement.transform.scale * (options.unitsPerMeter ?? 1), summary).toBeCloseTo(1, 6);
    expect(angle, summary).toBeLessThan(10);
    expect(offset, summary).toBeLessThan(0.02);
    expect(placement.decisions.up.confident, summary).toBe(true);
    expect(placement.decisions.facing.confident, summary).toBe(true);
    // What was added is gone: no floor, turntable or detached piece is left, and of the strays
    // only the few that fell against the body (which a registration will treat as noise).
    const bodyKept = placement.kept.filter((i) => i < raw.bodyPoints).length;
    const addedKept = placement.kept.length - bodyKept;
    if (options.floor || options.turntable) expect(placement.decisions.floor.choice, summary).toBe('removed');
    else expect(placement.decisions.floor.choice, summary).toBe('none found');
    expect(addedKept, summary).toBeLessThanOrEqual(2 + 0.05 * raw.strayPoints);
    // Nearly all of the body stays.
    expect(bodyKept / raw.bodyPoints, summary).toBeGreaterThan(0.97);
  });

  it('places a scan at a body scanner\'s density (213k vertices, strays, a floor, turned, mm) within 2 cm and 10°', () => {
    const dense = subdivide(body, 2);
    const raw = makeCase('dense', dense, { strays: true, floor: true, turnDegrees: 160, axes: Y_UP, unitsPerMeter: 1000 });
    expect(raw.positions.length / 3).toBeGreaterThan(200_000);
    const placement = placeRawScan(raw);
    expect(placement.transform.scale).toBeCloseTo(0.001, 9);
    expect(angleBetween(placement, raw)).toBeLessThan(10);
    const c = new Float64Array(3);
    for (let i = 0; i < raw.bodyPoints; i++) for (let k = 0; k < 3; k++) c[k] += raw.positions[3 * i + k] / raw.bodyPoints;
    const placed = applyPlacement(placement.transform, Float32Array.from(c));
    // The subdivided body's centroid is not the original's, so compare with the original's
    // placement of its own box: the middle across and the feet.
    const truth = new Float64Array(3);
    for (let i = 0; i < raw.bodyPoints; i++) for (let k = 0; k < 3; k++) truth[k] += dense.positions[3 * i + k] / raw.bodyPoints;
    const target = applyPlacement(reference.placement.transform, Float32Array.from(truth));
    expect(Math.hypot(placed[0] - target[0], placed[1] - target[1], placed[2] - target[2])).toBeLessThan(0.02);
    expect(placement.decisions.floor.choice).toBe('removed');
    expect(placement.kept.filter((i) => i >= raw.bodyPoints).length).toBeLessThanOrEqual(2 + 0.05 * raw.strayPoints);
    expect(placement.kept.filter((i) => i < raw.bodyPoints).length / raw.bodyPoints).toBeGreaterThan(0.97);
  });

  it('mirrors back a mesh whose triangles wind as a left-handed frame makes them, and only that', () => {
    const plain = placeRawScan(makeCase('plain', body, { axes: Y_UP, turnDegrees: 30 }));
    expect(plain.transform.mirrored).toBe(false);
    expect(plain.decisions.mirror.confident).toBe(true);
    expect(plain.decisions.mirror.note).toMatch(/counter-clockwise/);
    const mirroredMesh = makeCase('mirrored mesh', body, { mirror: true, axes: Y_UP, turnDegrees: 30 });
    const found = placeRawScan(mirroredMesh);
    expect(found.transform.mirrored).toBe(true);
    expect(found.decisions.mirror.confident).toBe(true);
    expect(found.decisions.mirror.note).toMatch(/wind clockwise/);
    expect(angleBetween(found, mirroredMesh)).toBeLessThan(10);
    // Told otherwise by hand, the file stays as it is.
    expect(placeRawScan(mirroredMesh, { mirrored: false }).transform.mirrored).toBe(false);
    // A point cloud has no winding: it is taken as it comes, and says it could not tell.
    const cloud = placeRawScan(makeCase('mirrored cloud', body, { mirror: true, pointCloud: 0.5 }));
    expect(cloud.transform.mirrored).toBe(false);
    expect(cloud.decisions.mirror.confident).toBe(false);
  });

  it('takes the one-click corrections: a mirrored file mirrored back, up and facing turned round, the unit set', () => {
    const raw = makeCase('mirrored', body, { mirror: true, axes: Y_UP, unitsPerMeter: 1000, turnDegrees: 30 });
    const placement = placeRawScan(raw, { mirrored: true });
    expect(placement.transform.mirrored).toBe(true);
    // Mirrored back, the product with the file's map is the identity itself, not a flip.
    const t = placement.transform;
    const product = multiply3(multiply3(t.rotation, MIRROR_X).map((v) => v * t.scale), raw.linear);
    const trace = product[0] + product[4] + product[8];
    expect((Math.acos(Math.min(1, (trace - 1) / 2)) * 180) / Math.PI).toBeLessThan(10);
    expect(placement.decisions.mirror.note).toBe('mirror: mirrored back (confident), set by hand');
    expect(placement.decisions.up.choice).toBe('+Y');
    // Each placed vertex lies where the truth has it (not on the other side).
    const placed = applyPlacement(t, raw.positions);
    const truth = applyPlacement(reference.placement.transform, body.positions);
    let worst = 0;
    for (let i = 0; i < raw.bodyPoints; i++) {
      worst = Math.max(worst, Math.hypot(placed[3 * i] - truth[3 * i], placed[3 * i + 1] - truth[3 * i + 1], placed[3 * i + 2] - truth[3 * i + 2]));
    }
    expect(worst).toBeLessThan(0.05);

    const plain = makeCase('plain', body, { axes: Y_UP });
    const flipped = placeRawScan(plain, { flipUp: true, flipFacing: true, unit: 'cm' });
    expect(flipped.decisions.up.choice).toBe('−Y');
    expect(flipped.decisions.facing.choice).toBe('−Z');
    expect(flipped.decisions.units.choice).toBe('cm');
    expect(flipped.transform.scale).toBe(0.01);
    expect(flipped.decisions.up.note).toMatch(/set by hand/);
  });

  it('refuses a handful of points, naming the problem', () => {
    expect(() => placeRawScan({ positions: new Float32Array(30), faces: null })).toThrow(/10 points, too few to be a body/);
  });
});

describe.each([
  ['male-b.ply', 1],
  ['female-c-mm.obj', 0.001],
] as const)('raw scan placement of %s', (file, toMeters) => {
  const other = loadBody(file, toMeters);
  const own = placeRawScan(other);
  it.each([
    ['Y-up, mm, turned 137°', { axes: Y_UP, unitsPerMeter: 1000, turnDegrees: 137 }],
    ['mirrored, upside down, cm', { mirror: true, axes: Z_DOWN, unitsPerMeter: 100 }],
    ['strays and a floor, turned 290°, inches', { strays: true, floor: true, turnDegrees: 290, unitsPerMeter: 1 / 0.0254 }],
    ['noisy point cloud with holes and a turntable, oblique', { pointCloud: 0.5, noise: 0.002, holes: true, turntable: 0.8, tilt: { axis: [1, -1, 0.3], degrees: 110 } }],
  ] as [string, CaseOptions][])('%s: within 2 cm and 10° of the truth', (name, options) => {
    const raw = makeCase(name, other, options, name.length);
    const placement = placeRawScan(raw);
    expect(angleBetween(placement, raw), name).toBeLessThan(10);
    const c = new Float64Array(3), truth = new Float64Array(3);
    for (let i = 0; i < raw.bodyIndex.length; i++) {
      if (raw.bodyIndex[i] < 0) continue;
      for (let k = 0; k < 3; k++) {
        c[k] += raw.positions[3 * raw.bodyIndex[i] + k] / raw.bodyPoints;
        truth[k] += other.positions[3 * i + k] / raw.bodyPoints;
      }
    }
    const placed = applyPlacement(placement.transform, Float32Array.from(c));
    const target = applyPlacement(own.transform, Float32Array.from(truth));
    if (raw.mirrored) target[0] = -target[0];
    expect(Math.hypot(placed[0] - target[0], placed[1] - target[1], placed[2] - target[2]), name).toBeLessThan(0.02);
    expect(placement.transform.scale * (options.unitsPerMeter ?? 1)).toBeCloseTo(1, 6);
    expect(placement.decisions.up.confident && placement.decisions.facing.confident, name).toBe(true);
  });
});

