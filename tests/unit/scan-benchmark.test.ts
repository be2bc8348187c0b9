/** The raw-scan benchmark's page half (scripts/bench-register.mjs): its reading of the sample,
 * its placement check and its rest-skin distance after the best rigid move. */
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { placementCheck, readScanSample, restSkinDistancesMm, SCAN_SAMPLE_FORMAT } from '../../scripts/bench-register.mjs';

const identity = [1, 0, 0, 0, 1, 0, 0, 0, 1];
/** Y up in the file: model z → file y, model y → file −z (a turn of −90° about x). */
const zToY = [1, 0, 0, 0, 0, 1, 0, -1, 0];
const yToZ = [1, 0, 0, 0, 0, -1, 0, 1, 0];

describe('the placement check', () => {
  it('accepts a placement that undoes the file\'s move, in any units and handedness', () => {
    const toFile = { rotation: zToY, scale: 1000, mirrored: true, translation: [5, 0, 3] };
    expect(placementCheck(toFile, { rotation: yToZ, scale: 0.001, mirrored: true, translation: [0, 0, 0] }).ok).toBe(true);
  });
  it('names a wrong unit, a kept mirror, a head-down or backwards placement', () => {
    const toFile = { rotation: identity, scale: 1, mirrored: false, translation: [0, 0, 0] };
    expect(placementCheck(toFile, { rotation: identity, scale: 0.01, mirrored: false, translation: [0, 0, 0] })).toMatchObject({ ok: false, scale: 0.01 });
    expect(placementCheck(toFile, { rotation: identity, scale: 1, mirrored: true, translation: [0, 0, 0] })).toMatchObject({ ok: false, handedness: 'mirrored' });
    const upsideDown = [1, 0, 0, 0, -1, 0, 0, 0, -1];
    expect(placementCheck(toFile, { rotation: upsideDown, scale: 1, mirrored: false, translation: [0, 0, 0] })).toMatchObject({ ok: false, up_error_deg: 180 });
    const turned = [-1, 0, 0, 0, -1, 0, 0, 0, 1];
    expect(placementCheck(toFile, { rotation: turned, scale: 1, mirrored: false, translation: [0, 0, 0] })).toMatchObject({ ok: false, facing_error_deg: 180 });
  });
});

describe('the rest skin\'s distance', () => {
  it('is zero for the same body moved and turned once aligned, not before, and counts a change of shape', () => {
    const truth = [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.3, 0.2, 0.1];
    const c = Math.cos(0.7);
    const s = Math.sin(0.7);
    const moved: number[] = [];
    for (let i = 0; i < truth.length; i += 3) moved.push(c * truth[i] - s * truth[i + 1] + 0.4, s * truth[i] + c * truth[i + 1] - 1, truth[i + 2] + 2);
    for (const d of restSkinDistancesMm(moved, truth, true)) expect(d).toBeLessThan(1e-6);
    expect(Math.min(...restSkinDistancesMm(moved, truth))).toBeGreaterThan(100);
    const bent = [...moved];
    bent[14] += 0.01;
    const distances = restSkinDistancesMm(bent, truth, true);
    expect(Math.max(...distances)).toBeGreaterThan(5);
    expect(Math.max(...distances)).toBeLessThan(10);
  });
});

describe('the sample\'s manifest', () => {
  const dir = mkdtempSync(join(tmpdir(), 'scan-benchmark-'));
  afterAll(() => rmSync(dir, { recursive: true, force: true }));
  const truth = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]);
  writeFileSync(join(dir, 'b0-skin.f32'), Buffer.from(truth.buffer));
  writeFileSync(join(dir, 'b0-wrap.f32'), Buffer.from(truth.buffer));
  writeFileSync(join(dir, 'b0-200k.ply'), 'ply\n');
  writeFileSync(join(dir, 'sphere.stl'), 'solid\n');
  const body = { id: 'b0-200k', file: 'b0-200k.ply', bench: true, expect: 'body', density: '200k',
    to_file: { rotation: identity, scale: 1, mirrored: false, translation: [0, 0, 0] }, truth_skin: 'b0-skin.f32', truth_wrap: 'b0-wrap.f32' };
  const sphere = { id: 'sphere', file: 'sphere.stl', bench: true, expect: 'refuse', kind: 'sphere' };
  const good = { format: SCAN_SAMPLE_FORMAT, sex: 'female', seed: 7, vertex_count: 3, scans: [body, sphere, { ...body, id: 'other', bench: false }] };
  const write = (manifest: unknown): void => writeFileSync(join(dir, 'manifest.json'), JSON.stringify(manifest));

  it('reads the scans marked for the page, with their truth', () => {
    write(good);
    const sample = readScanSample(dir, 'female');
    expect(sample.scans.map((s) => s.id)).toEqual(['b0-200k', 'sphere']);
    expect(Array.from(sample.scans[0].truthSkin!)).toEqual(Array.from(truth));
  });
  it('names what is wrong', () => {
    const cases: [unknown, RegExp][] = [
      [{ ...good, format: 'x/1' }, /format is "x\/1"/],
      [{ ...good, sex: 'male' }, /sex "male"/],
      [{ ...good, vertex_count: 4 }, /b0-skin\.f32: 36 bytes, not 12/],
      [{ ...good, scans: [{ ...body, file: 'gone.ply' }] }, /b0-200k.*gone\.ply is missing/],
      [{ ...good, scans: [{ ...body, expect: 'maybe' }] }, /expect is "maybe"/],
      [{ ...good, scans: [{ ...body, to_file: { rotation: [1] } }] }, /to_file needs/],
      [{ ...good, scans: [{ ...body, bench: false }] }, /no scan is marked bench/],
    ];
    for (const [manifest, message] of cases) {
      write(manifest);
      expect(() => readScanSample(dir, 'female')).toThrow(message);
    }
  });
});
