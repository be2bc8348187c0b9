/** Offline use: after one visit the service worker holds the app and the model bundle, and with
 * the network off the page loads, decodes an edit, fits an example scan and exports a mesh,
 * every response coming from the worker. (Run by the "offline" project, the one that allows
 * service workers.) */
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { expect, idle, openApp, test } from './guard';

const manifestBytes = readFileSync('public/models/manifest.json');
const manifest = JSON.parse(manifestBytes.toString('utf8')) as { files: Record<string, { path: string }> };

test('after one visit the page loads, decodes, fits an example scan and exports with the network off', async ({ page, context }) => {
  test.setTimeout(300_000);
  await openApp(page);
  await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: 60_000 });
  await expect(page.locator('.offline-status')).toHaveAttribute('data-offline', 'ready', { timeout: 120_000 });

  const stored = await page.evaluate(async () => {
    const out: Record<string, string[]> = {};
    for (const name of await caches.keys()) out[name] = (await (await caches.open(name)).keys()).map((r) => new URL(r.url).pathname);
    return out;
  });
  const modelCaches = Object.keys(stored).filter((name) => name.startsWith('tailorme-models-'));
  const appCaches = Object.keys(stored).filter((name) => name.startsWith('tailorme-app-'));
  // One bundle, named by its manifest's sha256, holding every file the manifest lists.
  expect(modelCaches).toEqual([`tailorme-models-${createHash('sha256').update(manifestBytes).digest('hex')}`]);
  const bundle = new Set(stored[modelCaches[0]]);
  for (const entry of Object.values(manifest.files)) expect(bundle.has(`/models/${entry.path}`), entry.path).toBe(true);
  expect(bundle.has('/models/manifest.json')).toBe(true);
  expect(appCaches).toHaveLength(1);
  const shell = stored[appCaches[0]];
  expect(shell).toContain('/index.html');
  expect(shell.some((path) => /\/assets\/ort-wasm-simd-threaded.*\.wasm$/.test(path))).toBe(true);
  expect(shell.some((path) => /\/assets\/kernels-.*\.wasm$/.test(path))).toBe(true);
  expect(shell).toContain('/examples/female-a.obj');
  expect(await page.evaluate(() => navigator.storage.persisted())).toBeDefined();

  await context.setOffline(true);
  const fromNetwork: string[] = [];
  const fromWorker = new Set<string>();
  page.on('response', (response) => {
    const url = response.url();
    if (response.fromServiceWorker()) fromWorker.add(new URL(url).pathname);
    else if (!url.startsWith('data:') && !url.startsWith('blob:')) fromNetwork.push(url);
  });
  await page.reload();
  await page.waitForFunction(() => window.__tailorme !== undefined);
  await idle(page);
  expect(await page.evaluate(() => navigator.onLine)).toBe(false);
  await expect(page.locator('#error')).toBeHidden();

  const codeBefore = (await page.evaluate(() => window.__tailorme!.state())).code;
  const slider = page.locator('[data-latent=arm_length] input[type=range]');
  await slider.focus();
  for (let i = 0; i < 10; i++) await slider.press('ArrowRight');
  await idle(page);
  expect((await page.evaluate(() => window.__tailorme!.state())).code).not.toEqual(codeBefore);

  const panel = page.locator('.scan-panel');
  await panel.scrollIntoViewIfNeeded();
  await panel.getByRole('button', { name: 'Try an example' }).click();
  await expect(panel.locator('.scan-result')).toBeVisible({ timeout: 180_000 });
  await idle(page);

  const download = page.waitForEvent('download');
  await page.locator('#export').click();
  const file = await download;
  expect(file.suggestedFilename()).toMatch(/\.obj$/);
  const text = readFileSync((await file.path())!, 'utf8');
  expect(text.split('\n').filter((line) => line.startsWith('v ')).length).toBe(13_348);
  expect(fromNetwork, 'responses that did not come from the service worker').toEqual([]);
  for (const path of ['/', '/models/manifest.json', '/models/female/decoder.onnx', '/models/female/fit.onnx', '/examples/female-a.obj']) {
    expect(fromWorker.has(path), `${path} served by the service worker`).toBe(true);
  }
  await context.setOffline(false);
});
