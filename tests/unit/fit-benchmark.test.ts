/** The fit benchmark's own arithmetic (scripts/bench-fit.mjs): the rigid move of a body's true
 * skin onto the scan as fitted, the skeleton error it gives, and the sample's checks. */
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { applyRigid, decodeFloat32, kabsch, readSampleManifest, SAMPLE_FORMAT, skeletonErrorMm } from '../../scripts/bench-fit.mjs';

/** Seeded points in a 1 m box. */
function points(count: number, seed: number): Float64Array {
  let s = seed;
  return Float64Array.from({ length: 3 * count }, () => (s = (s * 16807) % 2147483647) / 2147483647 - 0.5);
}

/** The rotation by `degrees` about the unit axis `axis` (row-major). */
function rotation(axis: [number, number, number], degrees: number): number[] {
  const [x, y, z] = axis;
  const c = Math.cos((degrees * Math.PI) / 180), s = Math.sin((degrees * Math.PI) / 180), k = 1 - c;
  return [c + x * x * k, x * y * k - z * s, x * z * k + y * s, y * x * k + z * s, c + y * y * k, y * z * k - x * s,
    z * x * k - y * s, z * y * k + x * s, c + z * z * k];
}

const toBase64 = (values: number[]): string => Buffer.from(new Float32Array(values).buffer).toString('base64');

describe('the rigid move of the true skin onto the scan (Kabsch, no scale)', () => {
  const source = points(400, 11);
  const axis: [number, number, number] = [0.48, -0.6, 0.64];
  for (const degrees of [0, 37, 179.5]) {
    it(`recovers a turn of ${degrees}° and a move`, () => {
      const move = { rotation: rotation(axis, degrees), translation: [0.4, -1.2, 2.5] };
      const found = kabsch(source, applyRigid(source, move));
      found.rotation.forEach((value, i) => expect(value).toBeCloseTo(move.rotation[i], 9));
      found.translation.forEach((value, i) => expect(value).toBeCloseTo(move.translation[i], 9));
    });
  }
  it('gives a rotation, never a reflection, for a mirrored target', () => {
    const mirrored = source.map((v, i) => (i % 3 === 0 ? -v : v));
    const { rotation: r } = kabsch(source, mirrored);
    const det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) + r[2] * (r[3] * r[7] - r[4] * r[6]);
    expect(det).toBeCloseTo(1, 9);
  });
});

describe('the skeleton error, Eq. (10) outside E', () => {
  const n = 50;
  const truthSkin = points(n, 3);
  const truthWrap = truthSkin.map((v) => 0.9 * v);
  const move = { rotation: rotation([0, 0, 1], 120), translation: [0.1, 0.2, -0.3] };
  const scanSkin = applyRigid(truthSkin, move);
  const movedWrap = applyRigid(truthWrap, move);
  const vertices = [1, 4, 9, 30];

  it('is 0 for the true wrap in the scan\'s frame, whatever frame the truth is given in', () => {
    const decoded = new Float64Array(6 * n);
    decoded.set(scanSkin, 0);
    decoded.set(movedWrap, 3 * n);
    expect(skeletonErrorMm({ decoded, scanSkin, truthSkin, truthWrap, vertices })).toBeCloseTo(0, 6);
  });
  it('is the mean over the listed vertices and x, y, z of the absolute difference, in mm', () => {
    const decoded = new Float64Array(6 * n);
    decoded.set(scanSkin, 0);
    decoded.set(movedWrap, 3 * n);
    for (const v of vertices) decoded[3 * n + 3 * v] += 0.003; // 3 mm along x
    decoded[3 * n + 3 * 2 + 1] += 0.5; // a vertex not listed (in E) does not count
    expect(skeletonErrorMm({ decoded, scanSkin, truthSkin, truthWrap, vertices })).toBeCloseTo(1, 6);
  });
  it('refuses geometry of another vertex count', () => {
    expect(() => skeletonErrorMm({ decoded: new Float64Array(6 * (n - 1)), scanSkin, truthSkin, truthWrap, vertices })).toThrow(/vertices/);
  });
});

describe('the sample\'s manifest', () => {
  const dir = mkdtempSync(join(tmpdir(), 'fit-benchmark-'));
  afterAll(() => rmSync(dir, { recursive: true, force: true }));
  const skin = [0, 0, 0, 1, 0, 0, 0, 1, 0];
  const body = { id: 'b001', file: 'b001.obj', truth_skin_f32: toBase64(skin), truth_wrap_f32: toBase64(skin.map((v) => 0.5 * v)),
    strata: { bmi: '40-55' }, python: { fit_skin_mae_mm: 2.9, fit_skeleton_mae_mm: 6.1, steps: 57, stop_reason: 'converged' } };
  const write = (manifest: unknown): void => writeFileSync(join(dir, 'manifest.json'), JSON.stringify(manifest));
  writeFileSync(join(dir, 'b001.obj'), 'v 0 0 0\n');

  it('decodes little-endian float32', () => {
    expect(Array.from(decodeFloat32(toBase64([1.5, -2, 3.25])))).toEqual([1.5, -2, 3.25]);
  });
  it('reads a good one', () => {
    write({ format: SAMPLE_FORMAT, sex: 'female', seed: 123, wrap_vertices_outside_e: [1, 2], bodies: [body] });
    const sample = readSampleManifest(dir, 'female');
    expect(sample.seed).toBe(123);
    expect(Array.from(sample.wrapVerticesOutsideE)).toEqual([1, 2]);
    expect(Array.from(sample.bodies[0].truthWrap)).toEqual(skin.map((v) => 0.5 * v));
  });
  it('names what is wrong', () => {
    const good = { format: SAMPLE_FORMAT, sex: 'female', seed: 1, wrap_vertices_outside_e: [1], bodies: [body] };
    const cases: [unknown, RegExp][] = [
      [{ ...good, format: 'other/1' }, /format is "other\/1"/],
      [{ ...good, sex: 'male' }, /sex "male", the bench asked for female/],
      [{ ...good, bodies: [] }, /bodies is not a list/],
      [{ ...good, wrap_vertices_outside_e: [3] }, /names vertex 3, the bodies have 3/],
      [{ ...good, bodies: [{ ...body, file: 'gone.obj' }] }, /b001.*gone\.obj is missing/],
      [{ ...good, bodies: [{ ...body, truth_wrap_f32: toBase64([1, 2, 3]) }] }, /b001.*not V × 3 each/],
      [{ ...good, bodies: [{ ...body, python: { fit_skin_mae_mm: 'x' } }] }, /python\.fit_skin_mae_mm/],
    ];
    for (const [manifest, message] of cases) {
      write(manifest);
      expect(() => readSampleManifest(dir, 'female')).toThrow(message);
    }
    writeFileSync(join(dir, 'manifest.json'), '{ not json');
    expect(() => readSampleManifest(dir, 'female')).toThrow(/not readable as JSON/);
  });
});
