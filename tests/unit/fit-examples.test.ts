/** The three example scans end to end in node: read, units, alignment, fit on the bundle of
 * their sex. Skipped when the examples or the bundle are missing. */
import { existsSync, readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { decodeInt32 } from '../../src/io/base64';
import type { Sex, TopologyJson } from '../../src/model/bundleTypes';
import type { OrtFitModel } from '../../src/fit/fitModel';
import { fitScan } from '../../src/fit/scanFit';
import { importScan } from '../../src/scan/importScan';
import { parseExampleList } from '../../src/scan/examples';
import { readScanPositions } from '../../src/scan/scanFile';
import { bundlePath, hasBundleFile, readBundleJson } from './bundleFiles';
import { bundleFitModel, FIT_GRAPHS } from './bundleFitModel';

const examplesDir = bundlePath('../examples/');
const examples = existsSync(`${examplesDir}examples.json`) ? parseExampleList(JSON.parse(readFileSync(`${examplesDir}examples.json`, 'utf8'))) : [];
const usable = examples.filter((e) => e.sex && [...FIT_GRAPHS, 'topology.json'].every((f) => hasBundleFile(`${e.sex}/${f}`)));

describe.skipIf(usable.length === 0)('example scans', () => {
  const models = new Map<Sex, { model: OrtFitModel; meanSkin: Float32Array; faces: Uint32Array }>();
  beforeAll(async () => {
    for (const sex of new Set(usable.map((e) => e.sex!))) {
      const { model, info } = await bundleFitModel(sex);
      const meanSkin = (await model.decode(Float32Array.from(info.mean_code))).slice(0, 3 * info.vertex_count);
      const faces = new Uint32Array(decodeInt32(readBundleJson<TopologyJson>(`${sex}/topology.json`).faces_i32_base64));
      models.set(sex, { model, meanSkin, faces });
    }
  }, 180_000);

  it.each(usable)('$file: read with the listed units, fitted at least as well as in the frame it comes in', async (example) => {
    const { model, meanSkin, faces } = models.get(example.sex!)!;
    const bytes = new Uint8Array(readFileSync(`${examplesDir}${example.file}`));
    const scan = importScan(example.file, bytes, meanSkin, faces);
    expect(scan.unit).toBe(example.units);
    expect(scan.heightM).toBeGreaterThan(1.3);
    expect(scan.mirrored).toBe(false);
    expect(scan.faces).toBe('template');
    expect(scan.notes).toEqual([]);
    expect(scan.stretchedEdgeShare).toBeLessThan(1e-4);
    const fit = await fitScan(model, scan.skin);
    // The examples are given in the model's own frame: fitted there as they are, without the
    // alignment, is the reference the placement must come close to. From the mean-skin
    // alignment it does within 1 % for bodies near the mean; female-a and male-b (1.87 and
    // 1.92 m, 178 and 123 mm RMS from the mean skin) end 3.6 % and 2.5 % above it.
    const raw = readScanPositions(example.file, bytes).positions;
    const inFrame = await fitScan(model, raw.map((v) => (example.units === 'mm' ? v / 1000 : v)), {}, undefined, undefined, { rounds: 0 });
    console.log(`${example.file}: ${scan.unit}, height ${(scan.heightM * 100).toFixed(1)} cm, aligned RMS ${(scan.alignedRmsM * 1000).toFixed(1)} mm;`,
      `fit ${fit.steps} steps (${fit.stopReason}), ${fit.placementRounds} re-alignments, skin MAE ${fit.encoderMaeMm.toFixed(2)} (encoder) → ${fit.startMaeMm.toFixed(2)} (start) → ${fit.maeMm.toFixed(2)} mm`,
      `(${inFrame.maeMm.toFixed(2)} mm fitted in the frame it comes in), ${fit.ms.toFixed(0)} ms`);
    expect(fit.maeMm).toBeLessThanOrEqual(fit.startMaeMm);
    // The start is the best of the encoder's code and the start steps' (FitModel.start).
    if (Number.isFinite(fit.encoderMaeMm)) expect(fit.startMaeMm).toBeLessThanOrEqual(fit.encoderMaeMm * (1 + 1e-6));
    expect(fit.placementRounds).toBeGreaterThan(0);
    expect(fit.maeMm).toBeLessThanOrEqual(1.05 * inFrame.maeMm);
    expect(fit.maeMm).toBeLessThan(15);
  }, 180_000);
});
