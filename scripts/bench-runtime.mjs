#!/usr/bin/env node
/** `node scripts/bench-runtime.mjs`: what the scan flow costs on top of the model view, in
 * headless Chromium on a production build served by `vite preview` (fresh browser context per
 * run, median of the runs):
 *   first_scan_fit_ms   an example scan chosen ("Try an example", through the test hook) → the
 *                       fitted person shown, in a page that has shown its first body but never
 *                       fitted a scan (so it includes setting up whatever the fit needs)
 *   memory_model_bytes  the page and its workers once the first body and its bones are shown
 *   memory_scan_bytes   the same once the fitted person is shown
 *   memory_scan_extra_bytes  the difference: what the scan flow holds
 *   setup_ms, fit_worker_ms, to_person_ms  of the first: until the file and the fit session
 *                       were ready, the fit in the worker, and file in hand → person shown
 * Memory is `performance.measureUserAgentSpecificMemory()` (the page is cross-origin isolated;
 * it counts the page and its dedicated workers), after a forced garbage collection over CDP.
 * Options: --json PATH, --runs N (default 3), --example FILE (default female-a.obj), --no-build. */
import { execFileSync } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { benchBase as base, benchVersions, commandOptions, median, memoryBytes, startBench } from './bench-page.mjs';

const args = process.argv.slice(2);
const option = commandOptions(args);
const jsonPath = option('json', null);
const runs = Number(option('runs', 3));
const example = option('example', 'female-a.obj');
const sex = example.startsWith('male') ? 'male' : 'female';

/** Both workers' and the page's memory: without cross-origin isolation the figure would leave
 * the workers out, so it is refused rather than reported. */
async function memory(page, cdp) {
  const { bytes, method } = await memoryBytes(page, cdp);
  if (!method.includes('workers')) throw new Error('the page is not cross-origin isolated');
  return bytes;
}

async function run(browser) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, serviceWorkers: 'block' });
  try {
    const page = await context.newPage();
    await page.goto(`${base}#sex=${sex}`);
    await page.waitForFunction(() => window.__tailorme?.info().firstBodyMs != null, null, { timeout: 120_000 });
    await page.evaluate(() => window.__tailorme.whenBonesReady());
    await page.waitForFunction(() => !document.querySelector('.scan-panel button:disabled'), null, { timeout: 60_000 });
    // The model worker goes idle (its wrap decoder started) before anything is measured.
    await page.waitForTimeout(1500);
    const cdp = await context.newCDPSession(page);
    const model = await memory(page, cdp);
    const { fitMs, report } = await page.evaluate(async (file) => {
      const hook = window.__tailorme;
      const started = performance.now();
      const report = await hook.scan.fitExample(file);
      await hook.whenIdle();
      return { fitMs: performance.now() - started, report };
    }, example);
    await page.waitForTimeout(500);
    const scan = await memory(page, cdp);
    // Of that: the fit session's set-up and the file read (before the file's bytes were in
    // hand and the session ready), the import, the fit in the worker, and the rest to the person.
    return { fitMs, model, scan, setupMs: fitMs - report.toPersonMs, importMs: report.importMs, fitWorkerMs: report.fit.fitMs,
      toPersonMs: report.toPersonMs };
  } finally {
    await context.close();
  }
}

async function main() {
  const started = performance.now();
  const { browser, close } = await startBench({ build: !args.includes('--no-build') });
  const versions = benchVersions(browser);
  const samples = [];
  try {
    for (let i = 0; i < runs; i++) samples.push(await run(browser));
  } finally {
    await close();
  }
  const results = {
    example, runs, date: new Date().toISOString(), machine: `${(await import('node:os')).cpus().length} cores`, versions,
    commit: execFileSync('git', ['rev-parse', '--short', 'HEAD'], { encoding: 'utf8' }).trim(),
    first_scan_fit_ms: Math.round(median(samples.map((s) => s.fitMs))),
    memory_model_bytes: median(samples.map((s) => s.model)),
    memory_scan_bytes: median(samples.map((s) => s.scan)),
    memory_scan_extra_bytes: median(samples.map((s) => s.scan - s.model)),
    setup_ms: Math.round(median(samples.map((s) => s.setupMs))),
    fit_worker_ms: Math.round(median(samples.map((s) => s.fitWorkerMs))),
    to_person_ms: Math.round(median(samples.map((s) => s.toPersonMs))),
    samples: samples.map((s) => ({ first_scan_fit_ms: Math.round(s.fitMs), setup_ms: Math.round(s.setupMs), import_ms: Math.round(s.importMs),
      fit_worker_ms: Math.round(s.fitWorkerMs), to_person_ms: Math.round(s.toPersonMs), memory_model_bytes: s.model, memory_scan_bytes: s.scan })),
    method: 'measureUserAgentSpecificMemory (page + workers) after CDP HeapProfiler.collectGarbage; fit timed in the page',
  };
  results.wall_seconds = Math.round((performance.now() - started) / 1000);
  console.log(JSON.stringify(results, null, 2));
  if (jsonPath) writeFileSync(jsonPath, JSON.stringify(results, null, 2) + '\n');
}

main().catch((error) => {
  console.error(error);
  process.exit(1);
});
