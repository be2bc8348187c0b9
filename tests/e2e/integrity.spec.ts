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
