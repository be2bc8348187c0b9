import { describe, expect, it } from 'vitest';
import { describeUnits, importScan, type ImportedScan } from '../../src/scan/importScan';
import { alignRigid, alignToSkin, applyRigid, reflectX } from '../../src/scan/rigidAlignment';
import { ScanError, type ScanErrorReason } from '../../src/scan/scanError';
import { guessUnits } from '../../src/scan/scanUnits';
import { measureVertexOrder, MAX_STRETCHED_SHARE } from '../../src/scan/vertexOrder';
import { axisRotation, permuteVertices, personCloud, personMesh, toAsciiPly, toBinaryPly, toObj } from './scanFixtures';

const N = 400;
const mean = personCloud(N, 3);
const template = personMesh();
const M = template.positions.length / 3;

function rotationZY(angleZ: number, angleY: number): Float64Array {
  const cz = Math.cos(angleZ), sz = Math.sin(angleZ), cy = Math.cos(angleY), sy = Math.sin(angleY);
  const rz = [cz, -sz, 0, sz, cz, 0, 0, 0, 1];
  const ry = [cy, 0, sy, 0, 1, 0, -sy, 0, cy];
  const r = new Float64Array(9);
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) r[3 * i + j] += rz[3 * i + k] * ry[3 * k + j];
  return r;
}

const maxDiff = (a: Float32Array, b: Float32Array): number => a.reduce((m, v, i) => Math.max(m, Math.abs(v - b[i])), 0);
const obj = (points: Float32Array, faces?: ArrayLike<number>): Uint8Array => new TextEncoder().encode(toObj(points, faces !== undefined, faces));
const load = (name: string, bytes: Uint8Array): ImportedScan => importScan(name, bytes, template.positions, template.faces);
function refusal(run: () => unknown): ScanError {
  try {
    run();
  } catch (error) {
    if (error instanceof ScanError) return error;
    throw error;
  }
  throw new Error('not refused');
}

describe('rigid alignment (Kabsch)', () => {
  it('undoes a rotation and translation exactly', () => {
    const moved = applyRigid(mean, { rotation: rotationZY(2.4, 0.3), translation: Float64Array.from([0.4, -1.2, 0.05]) });
    const { aligned, transform } = alignRigid(moved, mean);
    expect(maxDiff(aligned, mean)).toBeLessThan(1e-5);
    const r = transform.rotation;
    const det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) + r[2] * (r[3] * r[7] - r[4] * r[6]);
    expect(det).toBeCloseTo(1, 6);
  });
  it('a 180° turn is undone too (the eigenvector case Kabsch handles with a sign fix)', () => {
    const moved = applyRigid(mean, { rotation: rotationZY(Math.PI, 0), translation: new Float64Array(3) });
    expect(maxDiff(alignRigid(moved, mean).aligned, mean)).toBeLessThan(1e-5);
  });
  it('alignToSkin sets the height by the soles, not the centroid', () => {
    // A taller person (stretched up from the floor): the centroid lies higher, the soles do not.
    const taller = template.positions.map((v, i) => (i % 3 === 2 ? 1.1 * v : v));
    const lifted = applyRigid(taller, { rotation: axisRotation(0, 90), translation: Float64Array.from([0.2, 0.3, -0.4]) });
    const { aligned } = alignToSkin(lifted, template.positions);
    // (Up to the slight turn the best rotation of a different shape takes.)
    expect(maxDiff(aligned, taller)).toBeLessThan(1e-3);
    expect(Math.abs(alignRigid(lifted, template.positions).aligned[2] - taller[2])).toBeGreaterThan(0.05);
  });
});

describe('unit guess from the height along the longest axis', () => {
  it.each([['m', 1], ['cm', 100], ['mm', 1000]] as const)('%s', (unit, factor) => {
    const scaled = mean.map((v) => v * factor);
    const guess = guessUnits(scaled);
    expect(guess.unit).toBe(unit);
    expect(guess.heightM).toBeCloseTo(1.7, 1);
  });
  it.each([0, 1, 2] as const)('the same for a scan lying along axis %i, in mm', (axis) => {
    const lying = applyRigid(mean.map((v) => v * 1000), { rotation: axis === 2 ? axisRotation(0, 180) : axisRotation(axis === 0 ? 1 : 0, 90), translation: new Float64Array(3) });
    const guess = guessUnits(lying);
    expect(guess.unit).toBe('mm');
    expect(guess.heightM).toBeCloseTo(1.7, 1);
  });
  it('refuses a size that is no person in any unit', () => {
    expect(() => guessUnits(mean.map((v) => v * 10))).toThrow(/no person's height/);
  });
});

describe('importScan: bytes to an aligned scan in meters', () => {
  it('millimeter OBJ, rotated and shifted, comes back on the mean skin', () => {
    const moved = applyRigid(template.positions, { rotation: rotationZY(0.5, 0.05), translation: Float64Array.from([0.3, 0.2, 0.1]) });
    const scan = load('person-mm.obj', obj(moved.map((v) => v * 1000), template.faces));
    expect(scan.unit).toBe('mm');
    expect(scan.format).toBe('obj');
    expect(maxDiff(scan.skin, template.positions)).toBeLessThan(1e-4);
    expect(scan.mirrored).toBe(false);
    expect(scan.faces).toBe('template');
    expect(scan.notes).toEqual([]);
    expect(scan.turnedDegrees).toBeGreaterThan(25);
    expect(describeUnits(scan)).toMatch(/millimeters \(height 170\.0 cm\), aligned to the model \(turned \d+\.\d°, moved \d+\.\d cm\)/);
  });
  it('binary PLY in meters, in the frame already', () => {
    const scan = load('p.ply', toBinaryPly(template.positions, true));
    expect(scan.unit).toBe('m');
    expect(scan.alignedRmsM).toBeLessThan(1e-5);
    expect(describeUnits(scan)).toMatch(/already in the model's frame/);
  });
  it('always aligns: a scan near the frame lands where a far one does', () => {
    const person = personMesh(40, 24, 1.2).positions;
    const near = applyRigid(person, { rotation: axisRotation(2, 1), translation: Float64Array.from([0, 0, 0.02]) });
    const far = applyRigid(person, { rotation: axisRotation(1, 120), translation: Float64Array.from([3, -1, 2]) });
    const a = load('near.obj', obj(near));
    const b = load('far.obj', obj(far.map((v) => 100 * v)));
    expect(b.unit).toBe('cm');
    expect(maxDiff(a.skin, b.skin)).toBeLessThan(1e-5);
    expect(a.faces).toBe('none');
  });
  it('a mirrored scan (x negated) is detected, mirrored back and noted', () => {
    const moved = applyRigid(template.positions, { rotation: axisRotation(2, 40), translation: Float64Array.from([0.1, 0.5, 1]) });
    const scan = load('mirrored.obj', obj(reflectX(moved), template.faces));
    expect(scan.mirrored).toBe(true);
    expect(scan.notes).toEqual(['The scan was mirrored (left-handed axes: its left and right sides were swapped) and was mirrored back.']);
    expect(maxDiff(scan.skin, template.positions)).toBeLessThan(1e-5);
    expect(describeUnits(scan)).toMatch(/mirrored back/);
    // Mirrored by another axis: the same reflection up to a rotation.
    const byY = template.positions.map((v, i) => (i % 3 === 1 ? -v : v));
    expect(load('mirrored-y.obj', obj(byY)).mirrored).toBe(true);
  });
  it('a scan of the wrong vertex count is refused before anything else', () => {
    expect(() => load('p.obj', obj(personCloud(M - 1)))).toThrow(ScanError);
  });
});

describe('vertex order', () => {
  it('a shuffled scan and one with 5 % of its vertices moved are refused, pointing to registration', () => {
    for (const share of [1, 0.05]) {
      const error = refusal(() => load('shuffled.obj', obj(permuteVertices(template.positions, share))));
      expect(error.reason).toBe<ScanErrorReason>('vertex-order');
      expect(error.message).toMatch(/the scan's vertices are not in the template's order \(.* % of the template's edges .*\): register it to the template first/);
    }
  });
  it('a person of another shape and size in the template\'s order passes', () => {
    for (const girth of [0.6, 1.8]) {
      const other = personMesh(40, 24, girth).positions.map((v, i) => (i % 3 === 2 ? 1.25 * v : v));
      const check = measureVertexOrder(other, template.positions, template.faces);
      expect(check.stretchedShare).toBe(0);
      expect(load('other.obj', obj(other)).stretchedEdgeShare).toBe(0);
    }
    expect(measureVertexOrder(permuteVertices(template.positions, 0.05), template.positions, template.faces).stretchedShare)
      .toBeGreaterThan(3 * MAX_STRETCHED_SHARE);
  });
});

describe('faces in the file', () => {
  const lines = toObj(template.positions, true, template.faces).split('\n');
  const firstFace = lines.findIndex((l) => l.startsWith('f '));
  const withFace = (face: string): Uint8Array => {
    const copy = lines.slice();
    copy[firstFace + 1] = face;
    return new TextEncoder().encode(copy.join('\n'));
  };
  it('a face naming vertex 0 or one past the last is refused, naming the face and the index', () => {
    const zero = refusal(() => load('zero.obj', withFace('f 0 2 3')));
    expect(zero.reason).toBe<ScanErrorReason>('face-index');
    expect(zero.message).toMatch(new RegExp(`^face 2 \\(line ${firstFace + 2}\\) refers to vertex 0, but the file's vertices are numbered 1 to 960`));
    expect(refusal(() => load('big.obj', withFace('f 1 2 99999'))).message).toMatch(/^face 2 .* refers to vertex 99,999/);
    const ply = toAsciiPly(template.positions).replace(/\n3 3 4 5\n/, '\n3 3 4 960\n');
    expect(refusal(() => load('big.ply', new TextEncoder().encode(ply))).message).toMatch(/^face 2 refers to vertex 960, but the file's vertices are numbered 0 to 959/);
  });
  it('faces other than the template\'s are noted and ignored; the template\'s in any order and corner rotation are not', () => {
    const other = load('other.obj', obj(template.positions, Uint32Array.from({ length: 30 }, (_, i) => i)));
    expect(other.faces).toBe('different');
    expect(other.notes).toEqual(['The file\'s faces differ from the template\'s and are ignored.']);
    expect(load('ply.ply', new TextEncoder().encode(toAsciiPly(template.positions))).faces).toBe('different');
    const rotated = new Uint32Array(template.faces.length);
    const count = template.faces.length / 3;
    for (let f = 0; f < count; f++) {
      const g = count - 1 - f;
      const k = f % 3;
      for (let c = 0; c < 3; c++) rotated[3 * f + c] = template.faces[3 * g + (c + k) % 3];
    }
    const same = load('rotated.obj', obj(template.positions, rotated));
    expect(same.faces).toBe('template');
    expect(same.notes).toEqual([]);
    const reversed = template.faces.slice();
    for (let f = 0; f < reversed.length; f += 3) [reversed[f + 1], reversed[f + 2]] = [reversed[f + 2], reversed[f + 1]];
    expect(load('reversed.obj', obj(template.positions, reversed)).notes[0]).toMatch(/reversed/);
    // A mirroring exporter that reverses the triangles to keep normals outward: nothing to note but the mirroring.
    const mirrored = load('mirrored.obj', obj(reflectX(template.positions), reversed));
    expect(mirrored.faces).toBe('template-reversed');
    expect(mirrored.notes).toHaveLength(1);
  });
});
