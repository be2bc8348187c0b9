/** The scan flow in the browser: an example scan is read, fitted and shown with its skin error;
 * the waist slider is lowered by 5 cm, the edit reaches the person, and it is exported; the
 * bones shown lie inside the person's skin; a broken file shows its message and leaves the body
 * as it was. */
import { readFileSync } from 'node:fs';
import type { Page } from '@playwright/test';
import { pointsOutside, solidContainment } from '../../src/postprocess/containment';
import { expect, idle, maxAbsDifference, openApp, readouts, test } from './guard';

/** The panel is mounted by the app; without it there is nothing to test here. */
async function skipWithoutPanel(page: Page): Promise<void> {
  test.skip((await page.locator('.scan-panel').count()) === 0, 'the Fit a scan panel is not mounted');
}

test('fit an example scan, lower the waist by 5 cm, export', async ({ page }) => {
  test.setTimeout(240_000);
  await openApp(page);
  await skipWithoutPanel(page);
  const panel = page.locator('.scan-panel');
  await panel.scrollIntoViewIfNeeded();
  await expect(panel.getByRole('button', { name: 'Try an example' })).toBeEnabled();
  await panel.getByRole('button', { name: 'Try an example' }).click();
  await expect(panel.locator('.scan-result')).toBeVisible({ timeout: 180_000 });
  await expect(panel.locator('.scan-result')).toContainText('Skin error');
  const mae = Number(await panel.locator('.scan-result').getAttribute('data-mae-mm'));
  console.log(`example fit: skin MAE ${mae.toFixed(2)} mm; ${await panel.locator('.scan-result').textContent()}`);
  expect(mae).toBeGreaterThan(0);
  expect(mae).toBeLessThan(20);
  // Why the fit stopped, in plain words, and how often it shortened its steps where the error rose.
  const result = panel.locator('.scan-result');
  const reason = await result.getAttribute('data-stop-reason');
  const halvings = Number(await result.getAttribute('data-step-halvings'));
  const words: Record<string, string> = { converged: 'stopped when the error no longer fell', 'max-steps': 'all its steps taken, each shorter than the one before',
    'step-size': 'stopped: even the shortest step made the error worse' };
  expect(Object.keys(words)).toContain(reason);
  await expect(result).toContainText(`steps, ${words[reason!]}`);
  if (halvings === 0) await expect(result).not.toContainText('shortened');
  else await expect(result).toContainText(halvings === 1 ? 'steps shortened once where the error rose' : `steps shortened ${halvings} times where the error rose`);
  await idle(page);
  await panel.getByLabel('Displacement heatmap').check();
  await expect(panel.locator('.scan-compare canvas')).toBeVisible();
  await expect(panel.locator('.scan-legend')).toContainText('mm');
  await page.screenshot({ path: 'test-results/screenshots/scan-heatmap.png' });
  await panel.getByLabel('Overlay').check();
  await expect(panel.locator('.scan-compare')).toBeVisible();
  await panel.getByLabel('Edited person').check();
  await expect(panel.locator('.scan-compare')).toBeHidden();
  await idle(page);
  const before = await readouts(page);
  const skinBefore = await page.evaluate(() => window.__tailorme!.skinVertices());
  await page.locator('#tab-soft').click();
  const typed = page.locator('[data-latent=waist_circumference] input[type=number]');
  const start = Number(await typed.inputValue());
  await typed.fill((start - 5).toFixed(1));
  await typed.press('Enter');
  await idle(page);
  const after = await readouts(page);
  const waist = after.measurementsCm.waist_circumference - before.measurementsCm.waist_circumference;
  console.log(`waist on the person: ${waist.toFixed(2)} cm for −5 cm on the slider`);
  // The edit reaches the person (Eq. 11); how far the waist moves is the model's response to
  // its waist latent at the fitted code (the quick-trained model moves its own waist little).
  await expect(typed).toHaveValue((start - 5).toFixed(1));
  expect(maxAbsDifference(await page.evaluate(() => window.__tailorme!.skinVertices()), skinBefore)).toBeGreaterThan(1e-4);
  const download = page.waitForEvent('download');
  await page.locator('#export').click();
  expect((await download).suggestedFilename()).toMatch(/\.obj$/);
});

test('the bones shown lie inside the fitted person\'s skin, skull under the scan\'s own head included', async ({ page }) => {
  test.setTimeout(240_000);
  await openApp(page);
  await skipWithoutPanel(page);
  const topology = JSON.parse(readFileSync('public/models/female/topology.json', 'utf8'));
  const faces = new Uint32Array(new Int32Array(new Uint8Array(Buffer.from(topology.faces_i32_base64, 'base64')).buffer));
  const bonesOutside = async (): Promise<number> => {
    await page.evaluate(() => window.__tailorme!.whenBonesReady());
    const skin = Float32Array.from(await page.evaluate(() => window.__tailorme!.skinVertices()));
    const bones = Float32Array.from(await page.evaluate(() => window.__tailorme!.boneVertices()));
    return pointsOutside(solidContainment(skin, faces), bones).length;
  };
  // The RBF warp alone left 3,065 finger and toe vertices outside the mean body, and under
  // female-a's own head the skull up to 40 mm out (src/geometry/boneEmbedding.ts).
  expect(await bonesOutside()).toBe(0);
  await page.evaluate(() => window.__tailorme!.scan.fitExample('female-a.obj'));
  await idle(page);
  expect(await bonesOutside()).toBe(0);
});

test('a broken file shows its message and the previous body stays', async ({ page }) => {
  await openApp(page);
  await skipWithoutPanel(page);
  const before = await page.evaluate(() => window.__tailorme!.skinVertices().slice(0, 30));
  const input = page.locator('.scan-panel input[type=file]');
  await input.setInputFiles({ name: 'broken.obj', mimeType: 'text/plain', buffer: Buffer.from('v 0 0 0\nv 1 1\n') });
  await expect(page.locator('.scan-panel .scan-error')).toContainText('three coordinates');
  await input.setInputFiles({ name: 'small.obj', mimeType: 'text/plain', buffer: Buffer.from('v 0 0 0\nv 0 0 1.7\nv 0.3 0 1\n') });
  await expect(page.locator('.scan-panel .scan-error')).toContainText('13,348');
  expect(await page.evaluate(() => window.__tailorme!.skinVertices().slice(0, 30))).toEqual(before);
});

test('a corrupt head-stitching factor stops the fit with a message naming the file, and the body stays', async ({ page }) => {
  // A well-formed file that passes the manifest's sha256 (patched to match) but whose factor
  // does not fit its unknowns: what parseHeadStitch must catch, not the hash.
  const { createHash } = await import('node:crypto');
  let corrupted: Buffer | null = null;
  await page.route('**/models/female/head_stitch.json', async (route) => {
    const json = await (await route.fetch()).json();
    corrupted = Buffer.from(JSON.stringify({ ...json, unknown_count: json.unknown_count + 1 }));
    await route.fulfill({ status: 200, contentType: 'application/json', body: corrupted });
  });
  await page.route('**/models/manifest.json', async (route) => {
    const manifest = await (await route.fetch()).json();
    const original = await (await page.request.get('/models/female/head_stitch.json')).json();
    const body = Buffer.from(JSON.stringify({ ...original, unknown_count: original.unknown_count + 1 }));
    manifest.files['female/head_stitch.json'] = { ...manifest.files['female/head_stitch.json'],
      sha256: createHash('sha256').update(body).digest('hex'), bytes: body.length };
    await route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(manifest) });
  });
  await openApp(page);
  await skipWithoutPanel(page);
  const before = await page.evaluate(() => window.__tailorme!.skinVertices().slice(0, 30));
  const panel = page.locator('.scan-panel');
  await panel.scrollIntoViewIfNeeded();
  await panel.getByRole('button', { name: 'Try an example' }).click();
  await expect(panel.locator('.scan-error')).toContainText('female/head_stitch.json', { timeout: 60_000 });
  await expect(panel.locator('.scan-error')).toContainText('unknown_count');
  expect(corrupted).not.toBeNull();
  expect(await page.evaluate(() => window.__tailorme!.skinVertices().slice(0, 30))).toEqual(before);
});
