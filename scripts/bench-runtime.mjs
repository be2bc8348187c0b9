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
import { execFileSync, spawn } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { chromium } from '@playwright/test';

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 ? args[i + 1] : fallback;
};
const jsonPath = option('json', null);
const runs = Number(option('runs', 3));
const example = option('example', 'female-a.obj');
const sex = example.startsWith('male') ? 'male' : 'female';
const port = 4179;
const base = `http://127.0.0.1:${port}/`;
const chromiumArgs = ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
  '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--enable-blink-features=ForceEagerMeasureMemory',
  '--enable-precise-memory-info'];

const median = (values) => [...values].sort((a, b) => a - b)[Math.floor(values.length / 2)];

async function waitForServer(url, tries = 100) {
  for (let i = 0; i < tries; i++) {
    try {
      if ((await fetch(url)).ok) return;
    } catch { /* not up yet */ }
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error(`preview server at ${url} did not start`);
}

async function memory(page, cdp) {
  await cdp.send('HeapProfiler.collectGarbage');
  return page.evaluate(async () => {
    if (!self.crossOriginIsolated || !performance.measureUserAgentSpecificMemory) throw new Error('the page is not cross-origin isolated');
    return (await performance.measureUserAgentSpecificMemory()).bytes;
  });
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
  if (!args.includes('--no-build')) execFileSync('npm', ['run', 'build'], { stdio: 'inherit' });
  const server = spawn('npx', ['vite', 'preview', '--port', String(port), '--strictPort'], { stdio: 'ignore', detached: true });
  const stop = () => { try { process.kill(-server.pid); } catch { /* gone */ } };
  process.on('exit', stop);
  await waitForServer(base);
  const browser = await chromium.launch({ executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium', args: chromiumArgs });
  const samples = [];
  try {
    for (let i = 0; i < runs; i++) samples.push(await run(browser));
  } finally {
    await browser.close();
    stop();
  }
  const results = {
    example, runs, date: new Date().toISOString(), machine: `${(await import('node:os')).cpus().length} cores`,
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
  console.log(JSON.stringify(results, null, 2));
  if (jsonPath) writeFileSync(jsonPath, JSON.stringify(results, null, 2) + '\n');
}

main().catch((error) => {
  console.error(error);
  process.exit(1);
});
