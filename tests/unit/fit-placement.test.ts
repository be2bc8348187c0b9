/** A fit does not depend on where the scan is: the shipped female example moved, turned about
 * each axis, given in millimeters or mirrored fits to the same body (the model's decoding of
 * the fitted code, in the frame the model decodes in) as the file as shipped. Runs the real
 * bundle in node; skipped without it. */
import { existsSync, readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { decodeInt32 } from '../../src/io/base64';
import type { TopologyJson } from '../../src/model/bundleTypes';
import type { OrtFitModel } from '../../src/fit/fitModel';
import { fitScan, type ScanFit } from '../../src/fit/scanFit';
import { importScan } from '../../src/scan/importScan';
import { applyRigid, reflectX } from '../../src/scan/rigidAlignment';
import { ScanError } from '../../src/scan/scanError';
import { readScanPositions } from '../../src/scan/scanFile';
import { bundlePath, hasBundleFile, readBundleJson } from './bundleFiles';
import { bundleFitModel, FIT_GRAPHS } from './bundleFitModel';
import { axisRotation, permuteVertices, toObj } from './scanFixtures';

const file = bundlePath('../examples/female-a.obj');
const present = existsSync(file) && [...FIT_GRAPHS, 'topology.json'].every((f) => hasBundleFile(`female/${f}`));

/** Mean per-vertex distance, mm. */
const meanDistanceMm = (a: Float32Array, b: Float32Array): number => {
  let sum = 0;
  for (let i = 0; i < b.length; i += 3) sum += Math.hypot(a[i] - b[i], a[i + 1] - b[i + 1], a[i + 2] - b[i + 2]);
  return (1000 * sum) / (b.length / 3);
};
const turned = (points: Float32Array, rotation: Float64Array, translation = [0, 0, 0]): Float32Array =>
  applyRigid(points, { rotation, translation: Float64Array.from(translation) });

describe.skipIf(!present)('placement invariance of the fit (female-a)', () => {
  let model: OrtFitModel;
  let meanSkin: Float32Array;
  let faces: Uint32Array;
  let shipped: Float32Array;
  let reference: ScanFit;
  const fitBytes = async (name: string, bytes: Uint8Array) => {
    const scan = importScan(name, bytes, meanSkin, faces);
    return { scan, fit: await fitScan(model, scan.skin) };
  };
  const fitPoints = (name: string, points: Float32Array) => fitBytes(name, new TextEncoder().encode(toObj(points, true, faces)));

  beforeAll(async () => {
    const bundle = await bundleFitModel('female');
    model = bundle.model;
    meanSkin = (await model.decode(Float32Array.from(bundle.info.mean_code))).slice(0, 3 * bundle.info.vertex_count);
    faces = new Uint32Array(decodeInt32(readBundleJson<TopologyJson>('female/topology.json').faces_i32_base64));
    const bytes = new Uint8Array(readFileSync(file));
    shipped = readScanPositions('female-a.obj', bytes).positions;
    reference = (await fitBytes('female-a.obj', bytes)).fit;
  }, 120_000);

  it('the file as shipped fits nearly as well as fitted in the frame it comes in', async () => {
    const inFrame = await fitScan(model, shipped, {}, undefined, undefined, { rounds: 0 });
    // Re-placed from the mean-skin alignment, 178 mm RMS away for this 1.87 m tall woman, the
    // fit ends 3.6 % above the fit that starts in her own frame (fit-examples.test.ts).
    expect(reference.maeMm).toBeLessThanOrEqual(1.05 * inFrame.maeMm);
    // The scan as fitted lies within a few millimeters of the frame the file came in (3.9 mm
    // for her: the rounds stop where the skin error stops falling, near but not at her frame).
    expect(meanDistanceMm(reference.scanSkin, shipped)).toBeLessThan(5);
  }, 60_000);

  const lowest = (points: Float32Array): number => points.reduce((m, v, i) => (i % 3 === 2 ? Math.min(m, v) : m), Infinity);
  const placements: [string, () => Float32Array][] = [
    ['turned 180° about the vertical', () => turned(shipped, axisRotation(2, 180))],
    ['upside down (180° about x)', () => turned(shipped, axisRotation(0, 180))],
    ['stood on the floor and turned 90°', () => turned(shipped, axisRotation(2, 90), [0, 0, -lowest(shipped)])],
    ['in millimeters', () => shipped.map((v) => 1000 * v)],
    ['turned and moved arbitrarily, in centimeters', () => turned(shipped, Float64Array.from(
      [0.36, 0.48, -0.8, -0.8, 0.6, 0, 0.48, 0.64, 0.6]), [2.5, -4, 0.9]).map((v) => 100 * v)],
  ];
  it.each(placements)('%s: the same body within 0.1 mm', async (name, place) => {
    const { scan, fit } = await fitPoints('moved.obj', place());
    expect(scan.mirrored).toBe(false);
    const n = reference.scanSkin.length;
    console.log(`${name}: fitted skins ${meanDistanceMm(fit.decoded.subarray(0, n), reference.decoded.subarray(0, n)).toExponential(1)} mm apart,`,
      `scans as fitted ${meanDistanceMm(fit.scanSkin, reference.scanSkin).toExponential(1)} mm, skin error ${fit.maeMm.toFixed(3)} against ${reference.maeMm.toFixed(3)} mm`);
    expect(meanDistanceMm(fit.decoded.subarray(0, n), reference.decoded.subarray(0, n))).toBeLessThan(0.1);
    expect(meanDistanceMm(fit.scanSkin, reference.scanSkin)).toBeLessThan(0.1);
    expect(Math.abs(fit.maeMm - reference.maeMm)).toBeLessThan(0.01);
  }, 60_000);

  it('a mirrored copy is detected, mirrored back and fits like the original', async () => {
    const { scan, fit } = await fitPoints('mirrored.obj', turned(reflectX(shipped), axisRotation(2, 30), [0.4, 0, 0]));
    expect(scan.mirrored).toBe(true);
    expect(scan.notes.join(' ')).toMatch(/mirrored back/);
    const n = reference.scanSkin.length;
    expect(meanDistanceMm(fit.decoded.subarray(0, n), reference.decoded.subarray(0, n))).toBeLessThan(0.1);
    expect(meanDistanceMm(fit.scanSkin, reference.scanSkin)).toBeLessThan(0.1);
  }, 60_000);

  it.each([1, 0.05])('vertices in another order (share %s) are refused before the fit', (share) => {
    let caught: unknown = null;
    try {
      importScan('shuffled.obj', new TextEncoder().encode(toObj(permuteVertices(shipped, share), false)), meanSkin, faces);
    } catch (error) {
      caught = error;
    }
    expect(caught).toBeInstanceOf(ScanError);
    expect((caught as ScanError).reason).toBe('vertex-order');
    expect((caught as ScanError).message).toMatch(/register it to the template first/);
  });
});
