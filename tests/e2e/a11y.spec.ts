/** Accessibility and language in the browser: axe finds no serious or critical violation on the
 * main view and on each part opened (skeleton, soft tissue with every latent shown, the scan
 * panel, the files), in English and in German; every control is reached with Tab and shows its
 * focus; sliders speak their value in words and units; the language switch rewrites the page
 * and keeps the body; reduced motion turns transitions off. */
import AxeBuilder from '@axe-core/playwright';
import type { Page } from '@playwright/test';
import { expect, idle, openApp, test } from './guard';

const LANGUAGES = [
  { lang: 'en', path: '/', soft: 'Soft tissue', scan: 'Fit a scan' },
  { lang: 'de', path: '/?lang=de', soft: 'Weichgewebe', scan: 'Scan anpassen' },
] as const;

/** The serious and critical WCAG 2.1 A/AA violations axe finds on the page as it is now. */
async function violations(page: Page, part: string): Promise<string[]> {
  const { violations: found } = await new AxeBuilder({ page })
    .withTags(['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'best-practice'])
    .exclude('canvas')
    .analyze();
  return found.filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${part}: ${v.id} (${v.impact}) ${v.help}: ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join(', ')}`);
}

for (const { lang, path, soft, scan } of LANGUAGES) {
  test(`axe: no serious or critical violation on each part of the page (${lang})`, async ({ page }) => {
    await openApp(page, path);
    await expect(page.locator('html')).toHaveAttribute('lang', lang);
    const found = await violations(page, 'main view, skeleton tab');
    await page.locator('#panel-skeleton .show-all').click();
    found.push(...await violations(page, 'skeleton tab, all latents'));
    await page.getByRole('tab', { name: soft }).click();
    await expect(page.locator('#panel-soft')).toBeVisible();
    await page.locator('#panel-soft .show-all').click();
    found.push(...await violations(page, 'soft tissue tab, all latents'));
    const panel = page.locator('.scan-panel');
    await panel.scrollIntoViewIfNeeded();
    await expect(panel.getByRole('heading', { name: scan })).toBeVisible();
    await expect(panel.locator('.scan-examples button')).toBeEnabled();
    found.push(...await violations(page, 'scan panel'));
    await page.locator('section.files').scrollIntoViewIfNeeded();
    found.push(...await violations(page, 'files'));
    await page.locator('#density').fill('5');
    await page.locator('#density').press('Enter');
    await expect(page.locator('#notice')).toBeVisible();
    found.push(...await violations(page, 'notice shown'));
    expect(found).toEqual([]);
  });
}

test('axe on a fitted scan in German: result, quality, displays and legend', async ({ page }) => {
  test.setTimeout(300_000);
  await openApp(page, '/?lang=de');
  const panel = page.locator('.scan-panel');
  await panel.scrollIntoViewIfNeeded();
  await panel.getByRole('button', { name: 'Beispiel ausprobieren' }).click();
  await expect(panel.locator('.scan-result')).toBeVisible({ timeout: 240_000 });
  await expect(panel.locator('.scan-result')).toContainText(/Hautfehler .* \d+,\d\d mm/);
  await expect(panel.locator('.scan-quality')).toContainText(/Anpassung/);
  await idle(page);
  await panel.getByLabel('Abweichungskarte').check();
  await idle(page);
  await expect(panel.locator('.scan-legend')).toContainText('Abweichung vom Scan');
  expect(await violations(page, 'fitted scan, heatmap')).toEqual([]);
});

test('every control is reached with Tab, in page order, and shows a focus outline', async ({ page }) => {
  await openApp(page);
  const seen: { id: string; outline: string }[] = [];
  for (let i = 0; i < 400; i++) {
    await page.keyboard.press('Tab');
    const focus = await page.evaluate(() => {
      const active = document.activeElement as HTMLElement | null;
      if (!active || active === document.body) return null;
      // A file input sits unseen inside its label, which draws the outline.
      const drawn = active.matches('.file-button input') ? active.closest('label')! : active;
      const style = getComputedStyle(drawn);
      const id = active.id || `${active.tagName.toLowerCase()}${active.getAttribute('data-view') ? `[data-view=${active.getAttribute('data-view')}]` : ''}`
        + (active.getAttribute('data-opacity') ? `[data-opacity=${active.getAttribute('data-opacity')}]` : '')
        + (active.closest('[data-latent]') ? `@${active.closest('[data-latent]')!.getAttribute('data-latent')}` : '');
      return { id, outline: `${style.outlineStyle} ${style.outlineWidth}` };
    });
    if (!focus) continue;
    if (seen.length > 0 && focus.id === seen[0].id) break; // round the page once
    seen.push(focus);
  }
  const ids = seen.map((s) => s.id);
  for (const id of ['language', 'sex-female', 'reset', 'button[data-view=front]', 'button[data-view=back]', 'opacity',
    'button[data-opacity=1]', 'show-bones', 'show-wrap', 'resolve-collisions', 'tab-skeleton', 'random-spread',
    'random-group', 'random', 'density', 'export-layer', 'export-format', 'export', 'save-state', 'load-state']) {
    expect(ids, `${id} is reached with Tab`).toContain(id);
  }
  expect(ids.some((id) => id.endsWith('@arm_length'))).toBe(true);
  const unseen = seen.filter((s) => !/^solid \d+(\.\d+)?px$/.test(s.outline) || parseFloat(s.outline.split(' ')[1]) < 2);
  expect(unseen, 'focused controls without a visible outline').toEqual([]);
  // The tabs: arrow keys move between them, and the panel follows.
  await page.locator('#tab-skeleton').focus();
  await page.keyboard.press('ArrowRight');
  await expect(page.locator('#tab-soft')).toBeFocused();
  await expect(page.locator('#panel-soft')).toBeVisible();
  await page.keyboard.press('Space');
  await page.keyboard.press('Tab');
  await expect(page.locator('#panel-soft .slider-row input').first()).toBeFocused();
});

test('sliders speak their value in words and units, in either language', async ({ page }) => {
  await openApp(page);
  const arm = page.locator('[data-latent=arm_length] input[type=range]');
  await expect(arm).toHaveAttribute('aria-valuetext', /^Arm length \d+\.\d centimetres$/);
  await arm.focus();
  const before = await arm.getAttribute('aria-valuetext');
  await arm.press('ArrowRight');
  await idle(page);
  await expect(arm).not.toHaveAttribute('aria-valuetext', before!);
  await expect(page.locator('#opacity')).toHaveAttribute('aria-valuetext', 'Skin opacity 0.75');
  await page.locator('#language').selectOption('de');
  await expect(arm).toHaveAttribute('aria-valuetext', /^Armlänge \d+,\d Zentimeter$/);
  await expect(page.locator('[data-latent=skeleton_00] input[type=range]')).toHaveAttribute('aria-valuetext', /^Skelett 00 -?\d+,\d\d Standardabweichungen$/);
  await expect(page.locator('#opacity')).toHaveAttribute('aria-valuetext', 'Deckkraft der Haut 0,75');
});

test('the language switch rewrites the page and the notice shown, keeps the body and its link, and lives in the address', async ({ page }) => {
  await openApp(page);
  await page.locator('#random').click();
  await idle(page);
  await expect.poll(() => page.evaluate(() => location.hash)).toContain('z=');
  const skin = await page.evaluate(() => window.__tailorme!.skinVertices());
  const hash = await page.evaluate(() => location.hash);
  await expect(page.locator('[data-readout=height]')).toHaveText(/^\d+\.\d cm$/);

  await page.locator('#language').selectOption('de');
  await expect(page.locator('html')).toHaveAttribute('lang', 'de');
  expect(await page.evaluate(() => location.search)).toBe('?lang=de');
  expect(await page.evaluate(() => location.hash)).toBe(hash);
  await expect(page.locator('#tab-soft')).toHaveText('Weichgewebe');
  await expect(page.locator('#undo')).toHaveAttribute('title', 'Rückgängig (Strg+Z)');
  await expect(page.locator('#panel-skeleton h2')).toHaveText('Skelettlängen');
  await expect(page.locator('[data-readout=height]')).toHaveText(/^\d+,\d cm$/);
  await expect(page.locator('#readouts dt').first()).toHaveText('Körpergröße');
  await expect(page.locator('#random-spread option[value="1.5"]')).toHaveText('1,5 σ');
  await expect(page).toHaveTitle(/Körpermodell/);
  expect(await page.evaluate(() => window.__tailorme!.skinVertices())).toEqual(skin);

  // A reload keeps the language and the body; a notice comes in German.
  await page.reload();
  await page.waitForFunction(() => window.__tailorme !== undefined);
  await idle(page);
  await expect(page.locator('#language')).toHaveValue('de');
  await expect(page.locator('.scan-panel h2')).toHaveText('Scan anpassen');
  await page.locator('#density').fill('5');
  await page.locator('#density').press('Enter');
  await expect(page.locator('#notice-text')).toHaveText(/^Eine Dichte von 5 kg\/m³ wurde nicht übernommen/);

  // The notice still shown follows the switch back.
  await page.locator('#language').selectOption('en');
  await expect(page.locator('html')).toHaveAttribute('lang', 'en');
  await expect(page.locator('#notice-text')).toHaveText(/^A density of 5 kg\/m³ was not used: human bodies lie between 900 and 1100 kg\/m³\.$/);
  expect(await page.evaluate(() => location.search)).toBe('');
  await expect(page.locator('#tab-soft')).toHaveText('Soft tissue');
  await expect(page.locator('[data-readout=height]')).toHaveText(/^\d+\.\d cm$/);
});

test('with reduced motion asked for, nothing on the page transitions or animates', async ({ page }) => {
  await page.emulateMedia({ reducedMotion: 'reduce' });
  await openApp(page);
  const moving = await page.evaluate(() => Array.from(document.querySelectorAll<HTMLElement>('body *')).filter((e) => {
    const style = getComputedStyle(e);
    const seconds = (list: string) => list.split(',').map((d) => parseFloat(d)).some((d) => d > 0);
    return seconds(style.transitionDuration) || (style.animationName !== 'none' && seconds(style.animationDuration));
  }).map((e) => e.tagName));
  expect(moving).toEqual([]);
  expect(await page.evaluate(() => matchMedia('(prefers-reduced-motion: reduce)').matches)).toBe(true);
});

// Kiosk mode changes sizes and hides parts: axe again there, with its two dialogs open, in both
// languages (the kiosk's own file sets the language).
for (const language of ['en', 'de'] as const) {
  test(`axe in kiosk mode (${language}): the page, "Next person" and "Still there?"`, async ({ page }) => {
    test.setTimeout(120_000);
    await page.route('**/kiosk.json', (route) => route.fulfill({ status: 200, contentType: 'application/json',
      body: JSON.stringify({ enabled: true, idleTimeoutS: 10, idlePromptS: 30, language }) }));
    await openApp(page);
    await expect(page.locator('html')).toHaveClass(/kiosk/);
    await expect(page.locator('html')).toHaveAttribute('lang', language);
    const found = await violations(page, 'kiosk page');
    await page.locator('#next-person').click();
    await expect(page.locator('.kiosk-next-dialog')).toBeVisible();
    found.push(...await violations(page, 'next-person dialog'));
    await page.keyboard.press('Escape');
    await expect(page.locator('.kiosk-next-dialog')).toBeHidden();
    await expect(page.locator('.kiosk-idle-dialog')).toBeVisible({ timeout: 30_000 });
    found.push(...await violations(page, 'idle prompt'));
    expect(found).toEqual([]);
  });
}
