/** What the bench scripts share: their command-line options, the production build served by
 * `vite preview` on its own port, headless Debian Chromium with software WebGL and precise
 * memory figures, and the statistics they report. */
import { execFileSync, spawn } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { chromium } from '@playwright/test';

/** The bench's own port, apart from the dev server's and Playwright's (BENCH_PORT: another, so
 * that two checkouts can bench side by side). */
export const BENCH_PORT = Number(process.env.BENCH_PORT ?? 4179);
export const benchBase = `http://127.0.0.1:${BENCH_PORT}/`;

const chromiumArgs = ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
  '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--enable-blink-features=ForceEagerMeasureMemory',
  '--enable-precise-memory-info'];

/** `option('json', null)` is the value after `--json`, or the fallback. */
export function commandOptions(args = process.argv.slice(2)) {
  return (name, fallback) => {
    const i = args.indexOf(`--${name}`);
    return i >= 0 ? args[i + 1] : fallback;
  };
}

export const percentile = (values, p) => {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
};
export const median = (values) => percentile(values, 50);

async function waitForServer(url, tries = 100) {
  for (let i = 0; i < tries; i++) {
    try {
      if ((await fetch(url)).ok) return;
    } catch { /* not up yet */ }
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error(`preview server at ${url} did not start`);
}

/** Builds (unless `build` is false), serves the build and launches the browser; `close` stops
 * both (also when the process exits early). */
export async function startBench({ build = true } = {}) {
  if (build) execFileSync('npm', ['run', 'build'], { stdio: 'inherit' });
  const server = spawn('npx', ['vite', 'preview', '--port', String(BENCH_PORT), '--strictPort'], { stdio: 'ignore', detached: true });
  const stop = () => { try { process.kill(-server.pid); } catch { /* gone */ } };
  process.on('exit', stop);
  await waitForServer(benchBase);
  const browser = await chromium.launch({ executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium', args: chromiumArgs });
  return { browser, close: async () => { await browser.close(); stop(); } };
}

/** The page's and its workers' memory after a forced garbage collection. The page is
 * cross-origin isolated, so `measureUserAgentSpecificMemory` counts the workers too; without
 * it only the page's heap is available, and the method says so. */
export async function memoryBytes(page, cdp) {
  await cdp.send('HeapProfiler.collectGarbage');
  const measured = await page.evaluate(async () => {
    if (!self.crossOriginIsolated || !performance.measureUserAgentSpecificMemory) return null;
    return (await performance.measureUserAgentSpecificMemory()).bytes;
  });
  if (measured !== null) return { bytes: measured, method: 'measureUserAgentSpecificMemory (page + workers)' };
  const usage = await cdp.send('Runtime.getHeapUsage');
  return { bytes: usage.usedSize, method: 'Runtime.getHeapUsage (page only)' };
}

/** What a figure was measured with: Node, the browser and the runtime packages. */
export function benchVersions(browser) {
  const packageVersion = (name) => JSON.parse(readFileSync(`node_modules/${name}/package.json`, 'utf8')).version;
  return { node: process.version, chromium: browser.version(), 'onnxruntime-web': packageVersion('onnxruntime-web'),
    three: packageVersion('three'), '@playwright/test': packageVersion('@playwright/test') };
}

/** A sample's manifest.json in `dir`, read and checked for its format and sex; `fail` throws an
 * error naming the file and what is wrong with it (the samples' other fields are each bench's). */
export function readSampleFile(dir, format, sex) {
  const path = `${dir}/manifest.json`;
  let manifest;
  try {
    manifest = JSON.parse(readFileSync(path, 'utf8'));
  } catch (error) {
    throw new Error(`${path}: not readable as JSON (${error.message})`, { cause: error });
  }
  const fail = (what) => {
    throw new Error(`${path}: ${what}`);
  };
  if (manifest?.format !== format) fail(`format is ${JSON.stringify(manifest?.format)}, not "${format}"`);
  if (manifest.sex !== sex) fail(`the sample is of sex ${JSON.stringify(manifest.sex)}, the bench asked for ${sex}`);
  return { manifest, fail };
}

/** Shows the sex's model in the page and waits until it is loaded and idle (`what` names the
 * bench in the error when it is not, within `ms`). */
export async function showSex(page, sex, what, ms) {
  await page.evaluate(async ({ sex, what, ms }) => {
    const hook = window.__tailorme;
    const started = performance.now();
    if (hook.state().sex !== sex) document.getElementById(`sex-${sex}`).click();
    while (hook.state().sex !== sex || hook.info().sex !== sex) {
      if (performance.now() - started > ms) throw new Error(`${what}: the ${sex} model was not loaded after ${ms / 1000} s`);
      await new Promise((resolve) => setTimeout(resolve, 100));
    }
    await hook.whenIdle();
  }, { sex, what, ms });
}
