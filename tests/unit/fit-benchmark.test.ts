/** The fit benchmark's sample as scripts/bench-fit.mjs reads it: its checks, field by field. */
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { decodeFloat32, readSampleManifest, SAMPLE_FORMAT } from '../../scripts/bench-fit.mjs';

const toBase64 = (values: number[]): string => Buffer.from(new Float32Array(values).buffer).toString('base64');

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
