/** The page half of the shifted fit benchmark: the sample that `python -m training fit-benchmark
 * --sex S --out DIR` writes (DIR/fit-benchmark-<sex>-sample/: scans of bodies unlike the training
 * population as a clinic delivers them, in any units, turned, offset and noisy, each with its
 * noise-free skin and its own skeleton wrap) fitted in the page, through the scan panel's own
 * flow (window.__tailorme.scan.fitFile, src/ui/testHook.ts), and compared with the Python fit of
 * the same bodies. Per body:
 *   fit_skin_mae_mm      the panel's skin error, Eq. (10), of g(z̃) against the scan as fitted
 *   fit_skeleton_mae_mm  Eq. (10) of the decoded wrap outside region E against the body's own
 *                        wrap, the true body moved onto the scan as fitted by Kabsch
 *                        (src/fit/skeletonError.ts, computed in the page by scan.skeletonErrorMm)
 * The report (reports/bench-fit-<sex>.json) holds {median, p90, max} of both over the sample,
 * the steps and stop reasons, and per body the page's figures minus Python's, with their largest
 * absolute value page_vs_python_max_abs_mm (target ≤ 0.5 mm: the two fits agree).
 * Without the sample it says which command makes it and skips. */
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { benchBase, benchVersions, commandOptions, median, percentile, readSampleFile, showSex, startBench } from './bench-page.mjs';

export const SAMPLE_FORMAT = 'tailorme-fit-benchmark-sample/1';
export const DEFAULT_FIT_BENCHMARK_DIR = 'training/reports';
/** Deadlines of the page's waits: one fit (the panel's import and all its placement rounds),
 * and the rest (the model switched, the fitted code decoded again). */
const FIT_DEADLINE_MS = 300_000;
const WAIT_DEADLINE_MS = 120_000;

export const fitTargets = {
  fit_benchmark_skin_mae_mm: ['', null],
  fit_benchmark_skeleton_mae_mm: ['', null],
  fit_benchmark_steps: ['', null],
  page_vs_python_max_abs_mm: ['≤ 0.5', (v) => v <= 0.5],
  page_vs_python_figures_mm: ['≤ 0.5', (v) => Object.values(v).every((f) => Math.abs(f.median) <= 0.5 && Math.abs(f.p90) <= 0.5)],
};

export const sampleDirectory = (dir, sex) => `${dir.replace(/\/+$/, '')}/fit-benchmark-${sex}-sample`;

/** Little-endian float32 from base64 (the sample's arrays). */
export function decodeFloat32(base64) {
  const bytes = Buffer.from(base64, 'base64');
  if (bytes.length % 4 !== 0) throw new Error(`${bytes.length} bytes are no whole number of float32 values`);
  const out = new Float32Array(bytes.length / 4);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  for (let i = 0; i < out.length; i++) out[i] = view.getFloat32(4 * i, true);
  return out;
}

/** The sample's manifest, checked field by field; every refusal names the file and the field. */
export function readSampleManifest(dir, sex) {
  const { manifest, fail } = readSampleFile(dir, SAMPLE_FORMAT, sex);
  if (!Array.isArray(manifest.bodies) || manifest.bodies.length === 0) fail('bodies is not a list of at least one body');
  const outsideE = manifest.wrap_vertices_outside_e;
  if (!Array.isArray(outsideE) || outsideE.length === 0 || !outsideE.every((v) => Number.isInteger(v) && v >= 0)) {
    fail('wrap_vertices_outside_e is not a list of vertex indices');
  }
  const bodies = manifest.bodies.map((body, k) => {
    const where = `bodies[${k}]${typeof body?.id === 'string' ? ` (${body.id})` : ''}`;
    if (typeof body?.id !== 'string' || typeof body.file !== 'string') fail(`${where}: id and file must be strings`);
    if (!existsSync(`${dir}/${body.file}`)) fail(`${where}: its scan ${body.file} is missing from ${dir}`);
    let truthSkin, truthWrap;
    try {
      truthSkin = decodeFloat32(body.truth_skin_f32);
      truthWrap = decodeFloat32(body.truth_wrap_f32);
    } catch (error) {
      fail(`${where}: truth_skin_f32 / truth_wrap_f32: ${error.message}`);
    }
    if (truthSkin.length === 0 || truthSkin.length % 3 !== 0 || truthWrap.length !== truthSkin.length) {
      fail(`${where}: truth_skin_f32 has ${truthSkin.length} and truth_wrap_f32 ${truthWrap.length} values, not V × 3 each`);
    }
    if (!truthSkin.every(Number.isFinite) || !truthWrap.every(Number.isFinite)) fail(`${where}: a true coordinate is not finite`);
    const vertexCount = truthSkin.length / 3;
    const last = outsideE.reduce((a, b) => Math.max(a, b), 0);
    if (last >= vertexCount) fail(`wrap_vertices_outside_e names vertex ${last}, the bodies have ${vertexCount}`);
    const python = body.python ?? null;
    if (python && !(Number.isFinite(python.fit_skin_mae_mm) && Number.isFinite(python.fit_skeleton_mae_mm))) {
      fail(`${where}: python.fit_skin_mae_mm and python.fit_skeleton_mae_mm must be numbers`);
    }
    return { id: body.id, file: body.file, strata: body.strata ?? {}, python, truthSkin, truthWrap,
      truthSkinBase64: body.truth_skin_f32, truthWrapBase64: body.truth_wrap_f32 };
  });
  return { seed: manifest.seed ?? null, sex, wrapVerticesOutsideE: Int32Array.from(outsideE), bodies };
}

const spread = (values) => ({ median: +median(values).toFixed(3), p90: +percentile(values, 90).toFixed(3), max: +Math.max(...values).toFixed(3) });

/** Fits `scan` (bytes) in the page through the panel and returns its fit and geometry; every
 * wait has a deadline, so a stuck step fails with its name instead of hanging the bench. */
async function fitInPage(page, name, bytes, body, vertices) {
  return page.evaluate(async ({ name, base64, truthSkin, truthWrap, vertices, fitMs, waitMs }) => {
    const hook = window.__tailorme;
    const within = (what, promise, ms) => Promise.race([promise,
      new Promise((_, reject) => setTimeout(() => reject(new Error(`fit benchmark: ${what} took over ${ms / 1000} s`)), ms))]);
    const fromBase64 = (text) => Uint8Array.from(atob(text), (c) => c.charCodeAt(0));
    const floats = (text) => new Float32Array(fromBase64(text).buffer);
    const report = await within(`the fit of ${name}`, hook.scan.fitFile(name, fromBase64(base64).buffer), fitMs);
    const skeletonMm = await within(`the skeleton error of ${name}`,
      hook.scan.skeletonErrorMm(floats(truthSkin), floats(truthWrap), Int32Array.from(vertices)), waitMs);
    const { fit } = report;
    return { maeMm: fit.maeMm, startMaeMm: fit.startMaeMm, steps: fit.steps, stepHalvings: fit.stepHalvings, stopReason: fit.stopReason,
      fitMs: fit.fitMs, importMs: report.importMs, placementRounds: fit.placement.rounds, skeletonMm };
  }, { name, base64: Buffer.from(bytes).toString('base64'), truthSkin: body.truthSkinBase64, truthWrap: body.truthWrapBase64,
    vertices: Array.from(vertices), fitMs: FIT_DEADLINE_MS, waitMs: WAIT_DEADLINE_MS });
}

/** Runs the fit benchmark on an open bench page. Returns null (with a note) when the sample is
 * missing; else the figures to merge into the bench's results and the whole report. */
export async function benchFit(page, { sex, notes, dir = DEFAULT_FIT_BENCHMARK_DIR }) {
  const sampleDir = sampleDirectory(dir, sex);
  if (!existsSync(`${sampleDir}/manifest.json`)) {
    notes.push(`fit benchmark: no sample at ${sampleDir}/manifest.json; make it with \`python -m training fit-benchmark --sex ${sex} --out ${dir}\` `
      + '(or point --fit-benchmark-dir at its folder); skipped');
    return null;
  }
  const started = performance.now();
  const sample = readSampleManifest(sampleDir, sex);
  await page.waitForFunction(() => !!window.__tailorme?.scan, null, { timeout: WAIT_DEADLINE_MS });
  await showSex(page, sex, 'fit benchmark', WAIT_DEADLINE_MS);
  const bodies = [];
  for (const body of sample.bodies) {
    const fitted = await fitInPage(page, body.file, readFileSync(`${sampleDir}/${body.file}`), body, sample.wrapVerticesOutsideE);
    const skeletonMm = fitted.skeletonMm;
    const page_ = { fit_skin_mae_mm: +fitted.maeMm.toFixed(3), fit_skeleton_mae_mm: +skeletonMm.toFixed(3), steps: fitted.steps,
      stop_reason: fitted.stopReason, step_halvings: fitted.stepHalvings, placement_rounds: fitted.placementRounds,
      start_skin_mae_mm: +fitted.startMaeMm.toFixed(3), fit_ms: Math.round(fitted.fitMs), import_ms: Math.round(fitted.importMs) };
    const python = body.python;
    const difference = python ? { fit_skin_mae_mm: +(page_.fit_skin_mae_mm - python.fit_skin_mae_mm).toFixed(3),
      fit_skeleton_mae_mm: +(page_.fit_skeleton_mae_mm - python.fit_skeleton_mae_mm).toFixed(3) } : null;
    bodies.push({ id: body.id, file: body.file, strata: body.strata, page: page_, python, page_minus_python_mm: difference });
    console.log(`fit benchmark ${body.id}: skin ${page_.fit_skin_mae_mm} mm, skeleton ${page_.fit_skeleton_mae_mm} mm, `
      + `${page_.steps} steps (${page_.stop_reason}, ${page_.step_halvings} halvings)`
      + (difference ? `; page − python ${difference.fit_skin_mae_mm} / ${difference.fit_skeleton_mae_mm} mm` : '; no python figures'));
  }
  const compared = bodies.filter((b) => b.page_minus_python_mm);
  const reasons = {};
  for (const b of bodies) reasons[b.page.stop_reason] = (reasons[b.page.stop_reason] ?? 0) + 1;
  const figures = {
    fit_benchmark_bodies: bodies.length,
    fit_benchmark_skin_mae_mm: spread(bodies.map((b) => b.page.fit_skin_mae_mm)),
    fit_benchmark_skeleton_mae_mm: spread(bodies.map((b) => b.page.fit_skeleton_mae_mm)),
    fit_benchmark_steps: spread(bodies.map((b) => b.page.steps)),
    fit_benchmark_stop_reasons: reasons,
    page_vs_python_max_abs_mm: compared.length ? +Math.max(...compared.flatMap((b) => [Math.abs(b.page_minus_python_mm.fit_skin_mae_mm),
      Math.abs(b.page_minus_python_mm.fit_skeleton_mae_mm)])).toFixed(3) : null,
    // The sample's figures (median, p90) from the page minus the same from Python's fits of the same scans.
    page_vs_python_figures_mm: compared.length ? figureDifferences(compared) : null,
  };
  const seconds = Math.round((performance.now() - started) / 1000);
  notes.push(`fit benchmark: ${bodies.length} bodies of ${sampleDir} (seed ${sample.seed}) fitted through the scan panel; skin error median `
    + `${figures.fit_benchmark_skin_mae_mm.median} mm, skeleton wrap outside E median ${figures.fit_benchmark_skeleton_mae_mm.median} mm `
    + `(true wrap moved by Kabsch of the true skin onto the scan as fitted); page vs python largest |difference| `
    + `${figures.page_vs_python_max_abs_mm ?? 'n/a'} mm over ${compared.length} bodies; ${seconds} s`);
  const report = { sample: { dir: sampleDir, format: SAMPLE_FORMAT, seed: sample.seed, bodies: bodies.length,
    wrap_vertices_outside_e: sample.wrapVerticesOutsideE.length }, ...figures, bodies, fit_benchmark_seconds: seconds };
  return { figures, report };
}

/** Page minus Python of the sample's median and p90 of both errors, mm. */
function figureDifferences(bodies) {
  const out = {};
  for (const key of ['fit_skin_mae_mm', 'fit_skeleton_mae_mm']) {
    const page = spread(bodies.map((b) => b.page[key]));
    const python = spread(bodies.map((b) => b.python[key]));
    out[key] = { median: +(page.median - python.median).toFixed(3), p90: +(page.p90 - python.p90).toFixed(3) };
  }
  return out;
}

/** `node scripts/bench-fit.mjs [--sex S] [--fit-benchmark-dir DIR] [--json PATH] [--no-build]`:
 * the fit benchmark alone (`npm run bench -- --only fit` does the same inside the bench). */
async function main() {
  const option = commandOptions();
  const sex = option('sex', 'female');
  const { browser, close } = await startBench({ build: !process.argv.includes('--no-build') });
  try {
    const page = await browser.newPage();
    await page.goto(`${benchBase}#sex=${sex}`);
    await page.waitForFunction(() => window.__tailorme !== undefined, null, { timeout: WAIT_DEADLINE_MS });
    await page.evaluate(() => window.__tailorme.whenBonesReady());
    const notes = [];
    const result = await benchFit(page, { sex, notes, dir: option('fit-benchmark-dir', DEFAULT_FIT_BENCHMARK_DIR) });
    console.log(JSON.stringify({ sex, versions: benchVersions(browser), ...(result?.report ?? {}), notes }, null, 2));
  } finally {
    await close();
  }
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) await main();
