#!/usr/bin/env node
/** `npm run bench`: the app's figures on this machine, in headless Chromium (Debian's build,
 * software WebGL) on a production build served by `vite preview`.
 *   cold_start_ms     navigation to the first rendered body (fresh browser context, median of 3)
 *   decode_ms_p50/p95 slider change (a store edit) to the new geometry in the GPU buffers
 *   decode_torch_ms   the same decoder in torch on this machine (python -m training bench-decoder)
 *   heap_growth_pct   memory of the page and its workers after 1,000 decodes vs before
 *   bundle_bytes      bytes the page downloads (transfer size) for one sex, cold
 *   model_view_collision_*  the model view's collision step once an edit settles (skin pushed over
 *                     the skeleton), on seeded random bodies at 1σ, and soft tissue only at 2σ
 *                     (informational, no target)
 *   bmi_dial_*        the weight dial on 50 bodies over the BMI range (scripts/bench-dial.mjs)
 *   psychometric_*    the study fit against simulated observers (scripts/bench-study.mjs, node)
 *   software_render_* an edit to its frame drawn by software WebGL, in the participant's view and
 *                     the layered view (scripts/bench-render.mjs)
 *   fit_benchmark_*   the scan fit on the shifted sample of `python -m training fit-benchmark`
 *                     (bodies unlike the training population, as a clinic delivers them), skin and
 *                     skeleton errors and page vs python (scripts/bench-fit.mjs; skipped without it)
 *   scan_registration_* raw scans (own topology, posed, holed, noisy, any units and axes) of held-out
 *                     bodies registered in the page, and files that are no body refused, from the
 *                     sample of `python -m training scan-benchmark` (scripts/bench-register.mjs;
 *                     skipped without it)
 * Options: --json PATH, --sex female|male, --decodes N (timed decodes, default 200),
 *          --only render | dial | fit | register (that part alone, to --json; fit: reports/bench-fit-<sex>.json,
 *          register: reports/bench-register-<sex>.json unless --json),
 *          --render-edits N (timed edits per view, default 30), --no-fit, --fit-benchmark-dir DIR (default training/reports),
 *          --no-register, --scan-benchmark-dir DIR (default training/reports), --scan-limit N (first N per density),
 *          --no-dial, --dial-bodies N (default 50), --no-scan, --scan-samples N (random bodies, default 200), --scan-repeats N (fits per example, default 3),
 *          --no-build, --torch-weights PATH, --threads N (ORT threads, via ?threads=N; default: the app's). */
import { execFileSync } from 'node:child_process';
import { existsSync, writeFileSync } from 'node:fs';
import { benchScan, SCAN_SEEDS, scanTargets } from './bench-scan.mjs';
import { benchDial, DIAL_SEED, dialTargets } from './bench-dial.mjs';
import { benchStudy, STUDY_SEED, studyTargets } from './bench-study.mjs';
import { benchRender, renderTargets } from './bench-render.mjs';
import { benchFit, DEFAULT_FIT_BENCHMARK_DIR, fitTargets } from './bench-fit.mjs';
import { benchRegister, DEFAULT_SCAN_BENCHMARK_DIR, registerTargets } from './bench-register.mjs';
import { benchBase as base, benchVersions, commandOptions, median, memoryBytes, percentile, startBench } from './bench-page.mjs';

const args = process.argv.slice(2);
const option = commandOptions(args);
const only = option('only', null);
const onlyReports = { fit: 'bench-fit', register: 'bench-register' };
const jsonPath = option('json', onlyReports[only] ? `reports/${onlyReports[only]}-${option('sex', 'female')}.json` : null);
const sex = option('sex', 'female');
const timedDecodes = Number(option('decodes', 200));
const threadsQuery = option('threads', null) ? `?threads=${option('threads', null)}` : '';
const renderEdits = Number(option('render-edits', 30));
if (only !== null && !['render', 'dial', 'fit', 'register'].includes(only)) {
  throw new Error(`--only: "${only}" is not a part of the bench (render, dial, fit, register)`);
}
const fitBenchmarkDir = option('fit-benchmark-dir', DEFAULT_FIT_BENCHMARK_DIR);
const scanBenchmarkDir = option('scan-benchmark-dir', DEFAULT_SCAN_BENCHMARK_DIR);

/** The same decoder in torch: training/weights/<sex>.pt (committed with the bundle), else the
 * latest training checkpoint runs/<sex>/best.pt, else --torch-weights PATH. */
function torchDecodeMs() {
  const weights = option('torch-weights', [`training/weights/${sex}.pt`, `runs/${sex}/best.pt`].find(existsSync));
  if (!weights) return { value: null, note: `no torch weights for ${sex} (training/weights/${sex}.pt)` };
  try {
    const venv = execFileSync('bash', ['scripts/python-env.sh'], { encoding: 'utf8' }).trim();
    const out = execFileSync(`${venv}/bin/python`, ['-m', 'training', 'bench-decoder', '--sex', sex, '--weights', weights],
      { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], timeout: 600_000 });
    const line = out.trim().split('\n').reverse().find((l) => l.trim().startsWith('{'));
    const parsed = JSON.parse(line);
    return { value: +parsed.decode_torch_ms.toFixed(1), note: `torch: ${weights}, ${parsed.threads} threads, ${parsed.torch}` };
  } catch (error) {
    return { value: null, note: `torch bench unavailable: ${String(error.message ?? error).split('\n')[0]}` };
  }
}

async function coldStart(browser) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, serviceWorkers: 'block' });
  const page = await context.newPage();
  const responses = [];
  page.on('requestfinished', (request) => responses.push(request));
  await page.goto(`${base}${threadsQuery}#sex=${sex}`);
  await page.waitForFunction(() => window.__tailorme?.info().firstBodyMs != null, null, { timeout: 120_000 });
  const info = await page.evaluate(() => window.__tailorme.info());
  await page.evaluate(() => window.__tailorme.whenBonesReady());
  let transferred = 0;
  let decoded = 0;
  for (const request of responses) {
    const sizes = await request.sizes();
    transferred += sizes.responseBodySize + sizes.responseHeadersSize;
    const response = await request.response();
    decoded += response ? (await response.body()).length : 0;
  }
  return { context, page, coldMs: info.firstBodyMs, transferred, decoded, info };
}

function printTable(results, targets) {
  console.log(`\nTailorMe Web bench (${results.sex}, ${results.machine}, headless Chromium, wasm, ${results.ort_threads} thread(s))`);
  console.log('figure'.padEnd(40) + 'value'.padStart(14) + '  target');
  for (const [name, [target, ok]] of Object.entries(targets)) {
    const value = results[name];
    const mark = ok && value !== null && value !== undefined ? (ok(value) ? 'met' : 'NOT met') : '';
    console.log(name.padEnd(40) + (value !== null && typeof value === 'object' ? JSON.stringify(value) : String(value ?? '—')).padStart(14) + `  ${target} ${mark}`.trimEnd());
  }
  for (const note of results.notes) console.log(`note: ${note}`);
  if (jsonPath) {
    writeFileSync(jsonPath, JSON.stringify(results, null, 2) + '\n');
    console.log(`wrote ${jsonPath}`);
  }
}

/** `--only render` / `dial` / `fit` / `register`: one page load, then that part's figures
 * (written to --json like the whole bench's, with the versions, commit-free date and wall time;
 * the fit benchmark's nothing when its sample is missing). */
async function partOnly() {
  const { browser, close } = await startBench({ build: !args.includes('--no-build') });
  const benchStarted = performance.now();
  const results = { sex, part: only, machine: `${(await import('node:os')).cpus().length} cores`, date: new Date().toISOString(),
    versions: benchVersions(browser), seeds: only === 'dial' ? { weight_dial: DIAL_SEED } : {}, notes: [] };
  let targets;
  try {
    const { page, info } = await coldStart(browser);
    results.ort_threads = info.threads;
    if (only === 'render') {
      Object.assign(results, await benchRender(page, { edits: renderEdits, notes: results.notes }));
      const breakdown = Object.fromEntries(Object.keys(results).filter((k) => /^software_render_.*_(to_buffers|frame_turn|raster|frame_only)_ms_p50$/.test(k))
        .map((k) => [k, ['', null]]));
      targets = { ...renderTargets, ...breakdown };
    } else if (only === 'dial') {
      Object.assign(results, await benchDial(page, { notes: results.notes, sex, bodies: Number(option('dial-bodies', 50)) }));
      targets = dialTargets;
    } else if (only === 'register') {
      const registered = await benchRegister(page, { sex, notes: results.notes, dir: scanBenchmarkDir,
        limit: Number(option('scan-limit', Infinity)) });
      if (!registered) {
        for (const note of results.notes) console.log(`note: ${note}`);
        return;
      }
      results.seeds = { scan_benchmark_sample: registered.report.sample.seed };
      Object.assign(results, registered.report);
      targets = registerTargets;
    } else {
      const fit = await benchFit(page, { sex, notes: results.notes, dir: fitBenchmarkDir });
      if (!fit) {
        for (const note of results.notes) console.log(`note: ${note}`);
        return;
      }
      results.seeds = { fit_benchmark_sample: fit.report.sample.seed };
      Object.assign(results, fit.report);
      targets = fitTargets;
    }
  } finally {
    await close();
  }
  results.wall_seconds = Math.round((performance.now() - benchStarted) / 1000);
  printTable(results, targets);
}

async function main() {
  if (only !== null) return partOnly();
  const { browser, close } = await startBench({ build: !args.includes('--no-build') });
  const benchStarted = performance.now();
  const results = {
    sex, machine: `${(await import('node:os')).cpus().length} cores`, date: new Date().toISOString(),
    versions: benchVersions(browser),
    seeds: { ...SCAN_SEEDS, psychometric_observers: STUDY_SEED, weight_dial: DIAL_SEED }, notes: [],
  };
  try {
    const colds = [];
    let last = null;
    for (let i = 0; i < 3; i++) {
      if (last) await last.context.close();
      last = await coldStart(browser);
      colds.push(last.coldMs);
    }
    const { page, transferred, decoded, info } = last;
    results.cold_start_ms = Math.round(median(colds));
    results.cold_start_runs_ms = colds.map(Math.round);
    results.bundle_bytes = transferred;
    results.bundle_bytes_uncompressed = decoded;
    results.model_bytes_per_sex = info.bytesFetched;
    results.ort_threads = info.threads;
    results.ort_threads_note = info.threadsNote;
    results.cross_origin_isolated = await page.evaluate(() => self.crossOriginIsolated);

    // A slider drag: one latent (arm length) swept back and forth, each step a store edit; it
    // moves a soft-tissue latent as well, so both decoder parts run. `until`: 'drawn' (the layers
    // in the buffers, the decode figure) or 'readouts' (the readouts shown too); `softOnly`:
    // the soft-tissue latent alone, an edit whose wrap the worker keeps.
    const sweep = (rendering, until = 'drawn', softOnly = false) => page.evaluate(async ({ count, rendering, until, softOnly }) => {
      const hook = window.__tailorme;
      hook.pauseRendering(!rendering);
      const mean = hook.meanCode();
      const out = { total: [], inference: [], worker: [], wrapInWorker: 0 };
      for (let i = 0; i < count + 10; i++) {
        const code = mean.slice();
        if (!softOnly) code[49] = mean[49] + Math.sin(i / 7) * 1.5;
        code[60] = mean[60] + Math.cos(i / 5);
        const ms = await hook.timeDecode(code, until);
        const timings = hook.lastDecodeTimings();
        if (i >= 10) {
          out.total.push(ms);
          out.inference.push(timings.inferenceMs);
          out.worker.push(timings.workerMs);
          if (timings.wrapInWorker) out.wrapInWorker++;
        }
      }
      await hook.whenIdle();
      hook.pauseRendering(false);
      return out;
    }, { count: timedDecodes, rendering, until, softOnly });
    // The wrap decoder's worker starts once the first body and its bones are done; until it is
    // ready the model worker decodes both layers. The sweeps time the page once it is (decodes
    // every 50 ms until the wrap part runs there; how long that took is recorded).
    results.decode_parts_ready_after_ms = await page.evaluate(async () => {
      const hook = window.__tailorme;
      const started = performance.now();
      const code = hook.meanCode();
      for (let i = 1; performance.now() - started < 20_000; i++) {
        code[0] = hook.meanCode()[0] + 0.001 * i;
        await hook.timeDecode(code.slice());
        if (hook.lastDecodeTimings().wrapInWorker) return Math.round(performance.now() - started);
        await new Promise((resolve) => setTimeout(resolve, 50));
      }
      return null;
    });
    if (results.decode_parts_ready_after_ms === null) results.notes.push('decode: the wrap decoder\'s worker was not ready after 20 s; both layers decoded in one worker');
    const quiet = await sweep(false);
    results.decode_ms_p50 = +percentile(quiet.total, 50).toFixed(1);
    results.decode_ms_p95 = +percentile(quiet.total, 95).toFixed(1);
    results.decode_ort_run_ms_p50 = +percentile(quiet.inference, 50).toFixed(1);
    results.decode_wrap_in_worker = `${quiet.wrapInWorker} of ${quiet.total.length} timed decodes`;
    results.decode_worker_ms_p50 = +percentile(quiet.worker, 50).toFixed(1);
    // Where the rest goes, per decode: the model worker's work after both decoder parts are in
    // (the wrap's E rows, normals), and the two message hops plus the main thread's share (store
    // edit, buffers). The readings follow in a second message (decode_readouts_ms_p50).
    results.decode_post_ms_p50 = +percentile(quiet.worker.map((w, i) => w - quiet.inference[i]), 50).toFixed(1);
    results.decode_hops_main_ms_p50 = +percentile(quiet.total.map((t, i) => t - quiet.worker[i]), 50).toFixed(1);
    const withReadouts = await sweep(false, 'readouts');
    results.decode_readouts_ms_p50 = +percentile(withReadouts.total, 50).toFixed(1);
    const softOnly = await sweep(false, 'drawn', true);
    results.decode_soft_only_ms_p50 = +percentile(softOnly.total, 50).toFixed(1);
    const drawn = await sweep(true);
    results.decode_ms_p50_with_software_rendering = +percentile(drawn.total, 50).toFixed(1);
    Object.assign(results, await benchRender(page, { edits: renderEdits, notes: results.notes }));

    const cdp = await page.context().newCDPSession(page);
    const before = await memoryBytes(page, cdp);
    await page.evaluate(async () => {
      const hook = window.__tailorme;
      const mean = hook.meanCode();
      for (let i = 0; i < 1000; i++) {
        const code = mean.map((v, k) => v + 0.5 * Math.sin(i * 0.37 + k));
        await hook.timeDecode(code);
      }
      await hook.whenIdle();
    });
    const after = await memoryBytes(page, cdp);
    results.heap_before_bytes = before.bytes;
    results.heap_after_bytes = after.bytes;
    results.heap_growth_pct = +(((after.bytes - before.bytes) / before.bytes) * 100).toFixed(1);
    results.heap_method = after.method;

    // The model view's collision step on seeded random bodies (soft tissue only, then everything,
    // at 1σ; then soft tissue only at 2σ, where the pushed-out skin folds at armpits and wrists).
    const collisionSeed = 20261215;
    results.seeds = { ...results.seeds, model_view_collision: collisionSeed };
    const allSteps = await page.evaluate(async (seed) => {
      const hook = window.__tailorme;
      const out = [];
      for (const [group, sigma] of [['soft', 1], ['all', 1], ['soft', 2]]) {
        for (const code of hook.scan.randomCodes(10, sigma, seed, group)) {
          await hook.timeDecode(code);
          await hook.whenIdle();
          out.push({ group, sigma, step: hook.lastCollisionStep() });
        }
      }
      await hook.timeDecode(hook.meanCode());
      await hook.whenIdle();
      return out;
    }, collisionSeed);
    const steps = allSteps.filter((s) => s.sigma === 1);
    const ran = steps.filter((s) => s.step);
    const softAt2 = allSteps.filter((s) => s.sigma === 2 && s.step);
    results.model_view_collision_2sigma_soft_bodies = allSteps.length - steps.length;
    results.model_view_collision_2sigma_soft_wrap_outside = softAt2.reduce((sum, s) => sum + s.step.wrapOutside, 0);
    results.model_view_collision_2sigma_soft_bodies_with_outside = softAt2.filter((s) => s.step.wrapOutside > 0).length;
    results.model_view_collision_2sigma_soft_ms_p50 = softAt2.length ? +median(softAt2.map((s) => s.step.ms)).toFixed(1) : null;
    results.model_view_collision_bodies = steps.length;
    results.model_view_collision_ms_p50 = ran.length ? +median(ran.map((s) => s.step.ms)).toFixed(1) : null;
    results.model_view_collision_ms_max = ran.length ? +Math.max(...ran.map((s) => s.step.ms)).toFixed(1) : null;
    results.model_view_collision_skin_vertices_moved_p50 = ran.length ? median(ran.map((s) => s.step.skinVerticesMoved)) : 0;
    results.model_view_collision_skin_max_move_mm = ran.length ? +Math.max(...ran.map((s) => s.step.skinMaxMoveMm)).toFixed(1) : 0;
    results.model_view_collision_wrap_outside = ran.reduce((sum, s) => sum + s.step.wrapOutside, 0);
    results.notes.push(`model view: collision step (skin pushed 2.5 mm over the kept skeleton, ${ran[0]?.step.backend ?? 'n/a'}) on `
      + `${steps.length} seeded 1σ bodies (10 soft tissue only, 10 of everything), ${ran.length} of them changed: `
      + `median ${results.model_view_collision_ms_p50} ms, skin vertices moved > 0.5 mm median ${results.model_view_collision_skin_vertices_moved_p50}, `
      + `largest move ${results.model_view_collision_skin_max_move_mm} mm, wrap vertices left outside ${results.model_view_collision_wrap_outside}`);
    results.notes.push(`model view: the same on ${results.model_view_collision_2sigma_soft_bodies} seeded soft-tissue-only bodies at 2σ: `
      + `median ${results.model_view_collision_2sigma_soft_ms_p50} ms, wrap vertices left outside `
      + `${results.model_view_collision_2sigma_soft_wrap_outside} in ${results.model_view_collision_2sigma_soft_bodies_with_outside} bodies`);

    // The weight dial on bodies spread over the model's BMI range (scripts/bench-dial.mjs; --no-dial skips).
    if (!args.includes('--no-dial')) Object.assign(results, await benchDial(page, { notes: results.notes, sex,
      bodies: Number(option('dial-bodies', 50)) }));

    // The example scans fitted, edited and post-processed (scripts/bench-scan.mjs; --no-scan skips).
    if (!args.includes('--no-scan')) Object.assign(results, await benchScan(page, { sex, notes: results.notes,
      samples: Number(option('scan-samples', 200)), repeats: Number(option('scan-repeats', 3)) }));

    // The fit on the shifted sample of the Python fit benchmark (scripts/bench-fit.mjs; --no-fit
    // skips, and so does a missing sample, with a note naming the command that makes it).
    // A sample it cannot read is said in a note, and the figures measured so far are kept.
    if (!args.includes('--no-fit')) {
      try {
        const fit = await benchFit(page, { sex, notes: results.notes, dir: fitBenchmarkDir });
        if (fit) {
          results.seeds = { ...results.seeds, fit_benchmark_sample: fit.report.sample.seed };
          Object.assign(results, fit.figures, { fit_benchmark: fit.report });
        }
      } catch (error) {
        results.notes.push(`fit benchmark: not measured: ${error.message ?? error}`);
      }
    }

    // Raw scans registered and non-bodies refused (scripts/bench-register.mjs; --no-register
    // skips, and so does a missing sample, with a note naming the command that makes it).
    if (!args.includes('--no-register')) {
      try {
        const registered = await benchRegister(page, { sex, notes: results.notes, dir: scanBenchmarkDir });
        if (registered) {
          results.seeds = { ...results.seeds, scan_benchmark_sample: registered.report.sample.seed };
          Object.assign(results, registered.figures, { scan_benchmark: registered.report });
        }
      } catch (error) {
        results.notes.push(`scan benchmark: not measured: ${error.message ?? error}`);
      }
    }
  } finally {
    await close();
  }
  Object.assign(results, await benchStudy(results.notes));
  const torch = torchDecodeMs();
  results.decode_torch_ms = torch.value;
  if (torch.note) results.notes.push(torch.note);
  results.decode_vs_torch = torch.value ? +(results.decode_ms_p50 / torch.value).toFixed(2) : null;
  results.wall_seconds = Math.round((performance.now() - benchStarted) / 1000);

  const targets = {
    cold_start_ms: ['≤ 4000', (v) => v <= 4000],
    decode_ms_p50: ['≤ 33 and ≤ 1.5 × torch', (v) => v <= 33 && (!results.decode_torch_ms || v <= 1.5 * results.decode_torch_ms)],
    decode_ms_p95: ['', null],
    decode_ort_run_ms_p50: ['', null],
    decode_worker_ms_p50: ['', null],
    decode_post_ms_p50: ['', null],
    decode_hops_main_ms_p50: ['', null],
    decode_readouts_ms_p50: ['', null],
    decode_parts_ready_after_ms: ['', null],
    decode_soft_only_ms_p50: ['', null],
    decode_ms_p50_with_software_rendering: ['', null],
    ...renderTargets,
    decode_torch_ms: ['', null],
    heap_growth_pct: ['≤ 10', (v) => v <= 10],
    bundle_bytes: ['', null],
    model_bytes_per_sex: ['≤ 15 MB', (v) => v <= 15e6],
    model_view_collision_ms_p50: ['', null],
    model_view_collision_skin_max_move_mm: ['', null],
    model_view_collision_wrap_outside: ['', null],
    model_view_collision_2sigma_soft_wrap_outside: ['', null],
    ...scanTargets,
    ...(results.fit_benchmark ? fitTargets : {}),
    ...(results.scan_benchmark ? registerTargets : {}),
    ...dialTargets,
    ...studyTargets,
  };
  printTable(results, targets);
}

main().catch((error) => {
  console.error(error);
  process.exit(1);
});
