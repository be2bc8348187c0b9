/** The three example scans end to end in node: read, units, alignment, fit on the bundle of
 * their sex. Skipped when the examples or the bundle are missing. */
import { existsSync, readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import type { Sex } from '../../src/model/bundleTypes';
import type { OrtFitModel } from '../../src/fit/fitModel';
import { fitScan } from '../../src/fit/scanFit';
import { importScan } from '../../src/scan/importScan';
import { parseExampleList } from '../../src/scan/examples';
import { bundlePath, hasBundleFile } from './bundleFiles';
import { bundleFitModel, FIT_GRAPHS } from './bundleFitModel';

const examplesDir = bundlePath('../examples/');
const examples = existsSync(`${examplesDir}examples.json`) ? parseExampleList(JSON.parse(readFileSync(`${examplesDir}examples.json`, 'utf8'))) : [];
const usable = examples.filter((e) => e.sex && FIT_GRAPHS.every((f) => hasBundleFile(`${e.sex}/${f}`)));

describe.skipIf(usable.length === 0)('example scans', () => {
  const models = new Map<Sex, { model: OrtFitModel; meanSkin: Float32Array }>();
  beforeAll(async () => {
    for (const sex of new Set(usable.map((e) => e.sex!))) {
      const { model, info } = await bundleFitModel(sex);
      const meanSkin = (await model.decode(Float32Array.from(info.mean_code))).slice(0, 3 * info.vertex_count);
      models.set(sex, { model, meanSkin });
    }
  }, 180_000);

  it.each(usable)('$file: read with the listed units, fitted', async (example) => {
    const { model, meanSkin } = models.get(example.sex!)!;
    const scan = importScan(example.file, new Uint8Array(readFileSync(`${examplesDir}${example.file}`)), meanSkin);
    expect(scan.unit).toBe(example.units);
    expect(scan.heightM).toBeGreaterThan(1.3);
    const fit = await fitScan(model, scan.skin);
    console.log(`${example.file}: ${scan.unit}, height ${(scan.heightM * 100).toFixed(1)} cm, aligned RMS ${(scan.alignedRmsM * 1000).toFixed(1)} mm;`,
      `fit ${fit.steps} steps (${fit.stopReason}), skin MAE ${fit.encoderMaeMm.toFixed(2)} (encoder) → ${fit.startMaeMm.toFixed(2)} (start) → ${fit.maeMm.toFixed(2)} mm, ${fit.ms.toFixed(0)} ms`);
    expect(fit.maeMm).toBeLessThanOrEqual(fit.startMaeMm);
    // The start is the best of the encoder's code and the start steps' (FitModel.start).
    if (Number.isFinite(fit.encoderMaeMm)) expect(fit.startMaeMm).toBeLessThanOrEqual(fit.encoderMaeMm * (1 + 1e-6));
    expect(fit.maeMm).toBeLessThan(15);
  }, 180_000);
});
