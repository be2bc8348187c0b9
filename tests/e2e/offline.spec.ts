/** Offline use: after one visit the service worker holds the app and the model bundle, and with
 * the network off the page loads, decodes an edit, fits an example scan and exports a mesh,
 * every response coming from the worker. (Run by the "offline" project, the one that allows
 * service workers.) */
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import type { Page } from '@playwright/test';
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
  // The stored page kept its isolation headers (ORT's threads need them).
  expect(await page.evaluate(() => crossOriginIsolated)).toBe(true);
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

/** Every cache of the origin and the paths it holds. */
async function storedCaches(page: Page): Promise<Record<string, string[]>> {
  return page.evaluate(async () => {
    const out: Record<string, string[]> = {};
    for (const name of await caches.keys()) out[name] = (await (await caches.open(name)).keys()).map((r) => new URL(r.url).pathname);
    return out;
  });
}

const sha256 = (bytes: Buffer): string => createHash('sha256').update(bytes).digest('hex');

test('a new bundle on the server is stored beside the old one, serves only once complete, then replaces it', async ({ page, context }) => {
  test.setTimeout(300_000);
  await openApp(page);
  await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: 60_000 });
  await expect(page.locator('.offline-status')).toHaveAttribute('data-offline', 'ready', { timeout: 120_000 });
  const oldCache = `tailorme-models-${sha256(manifestBytes)}`;
  expect(Object.keys(await storedCaches(page))).toContain(oldCache);

  // The server now offers another manifest (the same files and one more field: another version),
  // and one of its files is slow to come, so the new bundle is incomplete for a while.
  const nextManifest = Buffer.from(JSON.stringify({ ...manifest, release: 'next' }, null, 2));
  const newCache = `tailorme-models-${sha256(nextManifest)}`;
  await context.route('**/models/manifest.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: nextManifest }));
  let release = (): void => undefined;
  const held = new Promise<void>((resolve) => {
    release = resolve;
  });
  let heldRequests = 0;
  await context.route('**/models/male/topology.json', async (route) => {
    heldRequests++;
    await held;
    await route.continue();
  });

  await page.reload();
  await page.waitForFunction(() => window.__tailorme !== undefined);
  await idle(page);
  await expect.poll(() => heldRequests, { timeout: 60_000 }).toBeGreaterThan(0);
  // The page is still given the old, complete bundle; the new one waits for its last file.
  const served = await page.evaluate(() => fetch('models/manifest.json').then((r) => r.text()));
  expect(sha256(Buffer.from(served))).toBe(sha256(manifestBytes));
  let stored = await storedCaches(page);
  expect(stored[oldCache]).toContain('/models/.complete');
  expect(stored[newCache]).toBeDefined();
  expect(stored[newCache]).not.toContain('/models/.complete');
  expect(stored[newCache]).not.toContain('/models/male/topology.json');
  await expect(page.locator('.offline-status')).toHaveAttribute('data-offline', 'ready');

  release();
  await expect.poll(async () => (await storedCaches(page))[newCache]?.includes('/models/.complete') ?? false, { timeout: 60_000 }).toBe(true);
  stored = await storedCaches(page);
  for (const entry of Object.values(manifest.files)) expect(stored[newCache]).toContain(`/models/${entry.path}`);

  // The next load is given the new bundle as a whole, and the old one is dropped.
  await page.reload();
  await page.waitForFunction(() => window.__tailorme !== undefined);
  await idle(page);
  const servedNext = await page.evaluate(() => fetch('models/manifest.json').then((r) => r.text()));
  expect(sha256(Buffer.from(servedNext))).toBe(sha256(nextManifest));
  await expect.poll(async () => Object.keys(await storedCaches(page)).filter((name) => name.startsWith('tailorme-models-')),
    { timeout: 60_000 }).toEqual([newCache]);
  await expect(page.locator('#error')).toBeHidden();
});
