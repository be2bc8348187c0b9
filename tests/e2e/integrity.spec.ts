import { expect, test } from '@playwright/test';

test('a corrupt bundle file stops the app with a message naming that file', async ({ page }) => {
  const errors: string[] = [];
  page.on('pageerror', (error) => errors.push(error.message));
  await page.route('**/models/female/topology.json', (route) => route.fulfill({ status: 200, body: '{"corrupt": true}' }));
  await page.goto('/');
  await expect(page.locator('#error')).toBeVisible();
  await expect(page.locator('#error')).toContainText('female/topology.json');
  await expect(page.locator('#error')).toContainText('corrupt');
  expect(errors).toEqual([]);
});

test('a model.json whose code correlation does not fit its latents stops the app with a message naming it', async ({ page }) => {
  // Hash-valid (the manifest is patched to match): what loadBodyAssets must catch, not the hash.
  const { readFileSync } = await import('node:fs');
  const { createHash } = await import('node:crypto');
  const info = JSON.parse(readFileSync('public/models/female/model.json', 'utf8'));
  const body = Buffer.from(JSON.stringify({ ...info, code_correlation: { ...info.code_correlation, size: 5 } }));
  await page.route('**/models/female/model.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body }));
  await page.route('**/models/manifest.json', async (route) => {
    const manifest = await (await route.fetch()).json();
    manifest.files['female/model.json'] = { ...manifest.files['female/model.json'],
      sha256: createHash('sha256').update(body).digest('hex'), bytes: body.length };
    await route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(manifest) });
  });
  await page.goto('/');
  await expect(page.locator('#error')).toBeVisible();
  await expect(page.locator('#error')).toContainText('female/model.json');
  await expect(page.locator('#error')).toContainText('code_correlation is 5 × 5');
});
