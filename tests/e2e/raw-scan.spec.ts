/** Raw scans in the page: a scan of its own topology, units and axes (the example scan resampled
 * to its triangles' centroids as a binary PLY point cloud, turned to Y-up and written in mm; the
 * example mesh as a binary STL) is read and placed in the scan worker, its placement shown in
 * words, then registered and fitted in the model worker at once, and the person shown with the
 * scan's distances as a heatmap with its legend in mm; a correction places and registers it
 * again; a sphere is refused with its reason and the previous body kept; a broken file is
 * refused; a registration can be cancelled; in German, with no serious axe violation. */
import { readFileSync } from 'node:fs';
import AxeBuilder from '@axe-core/playwright';
import type { Page } from '@playwright/test';
import { binaryPointCloudPly, binaryStl, exampleMesh, spherePoints, toYUp, triangleCentroids } from '../rawScanMakers';
import { expect, idle, openApp, test } from './guard';

const body = exampleMesh();
const cloudPly = (): Buffer => Buffer.from(binaryPointCloudPly(toYUp(triangleCentroids(body), 1000)));

async function skipWithoutPanel(page: Page): Promise<void> {
  test.skip((await page.locator('.scan-panel').count()) === 0, 'the Fit a scan panel is not mounted');
}

const firstSkin = (page: Page): Promise<number[]> => page.evaluate(() => window.__tailorme!.skinVertices().slice(0, 30));

test('a Y-up point cloud in mm is placed, registered and shown with its heatmap; a correction registers it again', async ({ page }) => {
  test.setTimeout(480_000);
  await openApp(page);
  await skipWithoutPanel(page);
  const panel = page.locator('.scan-panel');
  await panel.scrollIntoViewIfNeeded();
  const before = await firstSkin(page);
  await panel.locator('input[type=file]').setInputFiles({ name: 'cloud-mm.ply', mimeType: 'application/octet-stream', buffer: cloudPly() });
  const placement = panel.locator('.raw-placement');
  await expect(placement).toBeVisible({ timeout: 120_000 });
  await expect(placement.locator('li[data-question=units]')).toContainText('Units: millimetres');
  await expect(placement.locator('li[data-question=up]')).toHaveText('Up: the file\'s +Y axis');
  await expect(placement.locator('li[data-question=facing]')).toHaveText('Facing: the file\'s +Z axis');
  await expect(placement.locator('.raw-kept')).toContainText('(point cloud)');
  // Registration starts by itself: no click between the file and the person.
  const result = panel.locator('.raw-result');
  await expect(result).toBeVisible({ timeout: 420_000 });
  await expect(result).toContainText('median');
  await expect(result).toContainText('90th percentile');
  await expect(result).toContainText('coverage');
  const median = Number(await result.getAttribute('data-median-mm'));
  const coverage = Number(await result.getAttribute('data-coverage'));
  console.log(`point cloud: ${await result.textContent()} · ${await panel.locator('.scan-status').textContent()}`);
  expect(median).toBeGreaterThan(0);
  expect(median).toBeLessThan(15);
  expect(coverage).toBeGreaterThan(0.5);
  await expect(panel.locator('.raw-legend')).toContainText('mm');
  await expect(panel.locator('.raw-cloud canvas')).toBeVisible();
  await expect(panel.locator('.scan-result')).toContainText('Skin error');
  await idle(page);
  expect(await firstSkin(page)).not.toEqual(before);
  await page.screenshot({ path: 'test-results/screenshots/raw-scan-heatmap.png' });
  await panel.locator('.raw-cloud').scrollIntoViewIfNeeded();
  await panel.screenshot({ path: 'test-results/screenshots/raw-scan-panel.png' });

  // The scan's pose: the person's skin moves, and back to the rest pose for editing.
  const rest = await page.evaluate(() => window.__tailorme!.skinVertices());
  await panel.getByLabel('Show in the scan\'s pose').check();
  await expect.poll(async () => {
    const shown = await page.evaluate(() => window.__tailorme!.skinVertices());
    return shown.some((v, i) => Math.abs(v - rest[i]) > 1e-4);
  }, { timeout: 60_000 }).toBe(true);
  await panel.getByLabel('Show in the scan\'s pose').uncheck();
  await expect.poll(async () => {
    const shown = await page.evaluate(() => window.__tailorme!.skinVertices());
    return shown.every((v, i) => Math.abs(v - rest[i]) < 1e-5);
  }, { timeout: 60_000 }).toBe(true);

  // A correction, by keyboard: the units set by hand place and register the scan again.
  const units = panel.getByRole('combobox', { name: 'Units of the file' });
  await units.focus();
  await units.selectOption('mm');
  await expect(placement.locator('li[data-question=units]')).toContainText('set by hand', { timeout: 120_000 });
  await expect(result).toBeVisible({ timeout: 420_000 });
  const again = Number(await result.getAttribute('data-median-mm'));
  console.log(`registered again with the units set by hand: median ${again.toFixed(2)} mm`);
  expect(Math.abs(again - median)).toBeLessThan(1);
  await expect(panel.locator('.scan-error')).toBeHidden();

  // A correction button, pressed from the keyboard: mirrored back, placed and registered again.
  const mirror = panel.getByRole('button', { name: 'Mirror left and right' });
  await mirror.focus();
  await mirror.press('Enter');
  await expect(placement.locator('li[data-question=mirror]')).toContainText('Mirrored back (left and right swapped) (set by hand)', { timeout: 120_000 });
  await expect(result).toBeVisible({ timeout: 420_000 });
  const mirrored = Number(await result.getAttribute('data-median-mm'));
  console.log(`registered again mirrored by hand: median ${mirrored.toFixed(2)} mm`);
  expect(mirrored).toBeLessThan(15);
  await expect(panel.locator('.scan-error')).toBeHidden();
});

test('an STL registers through the test hook with its placement, distances, stage times and the registered skin', async ({ page }) => {
  test.setTimeout(480_000);
  await openApp(page);
  await skipWithoutPanel(page);
  const stl = Array.from(binaryStl(body));
  const report = await page.evaluate(async (bytes) => window.__tailorme!.scan.registerFile('body.stl', Uint8Array.from(bytes).buffer), stl);
  if (report.refused) throw new Error(`refused at ${report.stage}: ${report.message}`);
  console.log(`STL: shown after ${report.msToShown.toFixed(0)} ms; stages ${JSON.stringify(report.stageMs)}; ` +
    `median ${report.scanToModelMm.median.toFixed(2)} mm, p90 ${report.scanToModelMm.p90.toFixed(2)} mm, coverage ${report.coverage.toFixed(3)}, ` +
    `fit ${report.fitMaeMm.toFixed(2)} mm`);
  expect(report.placement).toMatchObject({ unit: 'm', up: '+Z', facing: '−Y', mirrored: false, confident: true, scale: 1 });
  expect(report.placement.rotation).toHaveLength(9);
  expect(report.registeredRestSkin).toHaveLength(3 * 13_348);
  expect(report.scanPointCount).toBeGreaterThan(10_000);
  expect(report.scanToModelMm.median).toBeLessThan(report.scanToModelMm.p90 + 1e-9);
  expect(report.scanToModelMm.median).toBeLessThan(15);
  expect(report.coverage).toBeGreaterThan(0.5);
  expect(report.fitMaeMm).toBeLessThan(20);
  for (const ms of Object.values(report.stageMs)) expect(ms).toBeGreaterThanOrEqual(0);
  await expect(page.locator('.scan-panel .raw-result')).toBeVisible();
});

test('the skeleton of a registered STL matches the one the same body gets as a registered scan', async ({ page }) => {
  test.setTimeout(480_000);
  await openApp(page);
  await skipWithoutPanel(page);
  const topology = JSON.parse(readFileSync('public/models/female/topology.json', 'utf8'));
  const eMask = Buffer.from(topology.e_mask_u8_base64, 'base64');
  const outsideE = Array.from({ length: eMask.length }, (_, v) => v).filter((v) => eMask[v] === 0);
  // The example fitted as the registered scan it is: its person's skin and wrap are the truth.
  await page.evaluate(() => window.__tailorme!.scan.fitExample('female-a.obj'));
  await idle(page);
  const truthSkin = await page.evaluate(() => window.__tailorme!.skinVertices());
  const truthWrap = await page.evaluate(() => window.__tailorme!.wrapVertices());
  const stl = Array.from(binaryStl(body));
  const report = await page.evaluate(async (bytes) => window.__tailorme!.scan.registerFile('body.stl', Uint8Array.from(bytes).buffer), stl);
  expect(report.refused).toBe(false);
  const errorMm = await page.evaluate(({ skin, wrap, vertices }) => window.__tailorme!.scan.skeletonErrorMm(Float32Array.from(skin),
    Float32Array.from(wrap), Int32Array.from(vertices)), { skin: truthSkin, wrap: truthWrap, vertices: outsideE });
  console.log(`skeleton of the registered STL against the registered scan's: ${errorMm.toFixed(2)} mm over ${outsideE.length} wrap vertices`);
  expect(Number.isFinite(errorMm)).toBe(true);
  expect(errorMm).toBeLessThan(15);
});

test('a sphere dropped on the panel is refused with its reason, and the previous body stays', async ({ page }) => {
  test.setTimeout(240_000);
  await openApp(page);
  await skipWithoutPanel(page);
  const before = await firstSkin(page);
  const sphere = Array.from(binaryPointCloudPly(spherePoints(20_000, 0.85)));
  const drop = await page.evaluateHandle((bytes) => {
    const transfer = new DataTransfer();
    transfer.items.add(new File([Uint8Array.from(bytes)], 'ball.ply', { type: 'application/octet-stream' }));
    return transfer;
  }, sphere);
  await page.locator('.scan-panel .scan-drop').dispatchEvent('drop', { dataTransfer: drop });
  const error = page.locator('.scan-panel .scan-error');
  await expect(error).toBeVisible({ timeout: 200_000 });
  await expect(error).toContainText('This does not look like a standing person');
  await expect(error).toContainText('The body shown is unchanged');
  console.log(`sphere: ${await error.textContent()}`);
  await idle(page);
  expect(await firstSkin(page)).toEqual(before);
});

test('a broken raw file is refused with its reason, and the previous body stays', async ({ page }) => {
  await openApp(page);
  await skipWithoutPanel(page);
  const before = await firstSkin(page);
  const stl = binaryStl(body);
  const cut = Buffer.from(stl.subarray(0, stl.length - 1000));
  await page.locator('.scan-panel input[type=file]').setInputFiles({ name: 'cut.stl', mimeType: 'model/stl', buffer: cut });
  const error = page.locator('.scan-panel .scan-error');
  await expect(error).toContainText('Cannot use cut.stl', { timeout: 60_000 });
  console.log(`cut STL: ${await error.textContent()}`);
  const report = await page.evaluate(async () => window.__tailorme!.scan.registerFile('garbage.bin',
    Uint8Array.from({ length: 4096 }, (_, i) => (i * 131) % 256).buffer));
  expect(report).toMatchObject({ refused: true, stage: 'reading', reason: 'binary-garbage' });
  // Over the raw limit (256 MB): refused on the page before the file is read or sent anywhere.
  const huge = await page.evaluate(async () => window.__tailorme!.scan.registerFile('huge.stl', new ArrayBuffer(256 * 1024 * 1024 + 1)));
  expect(huge).toMatchObject({ refused: true, stage: 'reading', reason: 'too-large' });
  await expect(error).toContainText('huge.stl is 256.0 MB; scans over 256 MB are refused');
  expect(await firstSkin(page)).toEqual(before);
});

test('cancel during registration keeps the body shown', async ({ page }) => {
  test.setTimeout(240_000);
  await openApp(page);
  await skipWithoutPanel(page);
  const before = await firstSkin(page);
  const panel = page.locator('.scan-panel');
  await panel.locator('input[type=file]').setInputFiles({ name: 'cloud-mm.ply', mimeType: 'application/octet-stream', buffer: cloudPly() });
  await expect(panel.locator('.raw-placement')).toBeVisible({ timeout: 120_000 });
  await panel.getByRole('button', { name: 'Cancel' }).click();
  const error = panel.locator('.scan-error');
  await expect(error).toContainText('cancelled', { timeout: 200_000 });
  await expect(error).toContainText('the body shown is unchanged');
  await expect(panel.getByRole('button', { name: 'Cancel' })).toBeHidden();
  await expect(panel.locator('.raw-result')).toBeHidden();
  await idle(page);
  expect(await firstSkin(page)).toEqual(before);
});

test('a registered raw scan in German: the placement, distances and legend in its words, and no serious axe violation', async ({ page }) => {
  test.setTimeout(480_000);
  await openApp(page, '/?lang=de');
  await skipWithoutPanel(page);
  const panel = page.locator('.scan-panel');
  await panel.locator('input[type=file]').setInputFiles({ name: 'wolke-mm.ply', mimeType: 'application/octet-stream', buffer: cloudPly() });
  const placement = panel.locator('.raw-placement');
  await expect(placement.locator('li[data-question=units]')).toContainText(/Einheit: Millimeter, \d+ cm groß/, { timeout: 120_000 });
  await expect(placement.locator('li[data-question=up]')).toHaveText('Oben: die +Y-Achse der Datei');
  await expect(placement.getByRole('button', { name: 'Oben und unten tauschen' })).toBeVisible();
  const result = panel.locator('.raw-result');
  await expect(result).toBeVisible({ timeout: 420_000 });
  await expect(result).toContainText(/Median \d+,\d mm, 90\. Perzentil \d+,\d mm · Abdeckung \d+ % des Körpers/);
  await expect(panel.locator('.raw-legend')).toContainText('Abstand jedes Scanpunkts');
  await idle(page);
  const { violations } = await new AxeBuilder({ page }).withTags(['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'best-practice'])
    .exclude('canvas').analyze();
  const serious = violations.filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${v.id} (${v.impact}) ${v.help}: ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join(', ')}`);
  expect(serious).toEqual([]);
});
