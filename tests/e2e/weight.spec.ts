import { expect, idle, maxAbsDifference, openApp, readouts, test } from './guard';

// The weight dial moves the soft tissue alone: the BMI on the mesh changes by the percentage
// asked, the skeleton wrap (outside region E) stays to the bit, the stature within 2 mm; a drag
// or a run of key presses is one undo step.
test('the weight dial by keyboard: +10 % of BMI on the mesh, the skeleton kept, one undo step back', async ({ page }) => {
  await openApp(page);
  const before = await readouts(page);
  const wrapBefore = await page.evaluate(() => window.__tailorme!.skeletonWrapVertices());
  const dial = page.locator('#weight-dial');
  await dial.focus();
  for (let i = 0; i < 10; i++) await dial.press('ArrowRight');
  await expect(dial).toHaveAttribute('aria-valuetext', /\+10 percent/);
  await expect(page.locator('#weight-dial-value')).toHaveText('+10 % of BMI');
  await page.waitForFunction(() => window.__tailorme!.state().code.length > 0 && document.querySelector('#weight-dial-bmi')!.textContent !== '');
  await idle(page);
  const after = await readouts(page);
  const change = 100 * (after.bmi / before.bmi - 1);
  console.log(`BMI ${before.bmi.toFixed(2)} → ${after.bmi.toFixed(2)} kg/m² (${change.toFixed(2)} %), stature ${(10 * (after.heightCm - before.heightCm)).toFixed(2)} mm`);
  expect(Math.abs(change - 10)).toBeLessThan(0.5);
  expect(Math.abs(after.heightCm - before.heightCm)).toBeLessThan(0.2);
  const wrapAfter = await page.evaluate(() => window.__tailorme!.skeletonWrapVertices());
  expect(maxAbsDifference(wrapBefore, wrapAfter)).toBe(0);
  await page.locator('#undo').click();
  await idle(page);
  expect((await readouts(page)).bmi).toBeCloseTo(before.bmi, 6);
  await expect(page.locator('#weight-dial-value')).toHaveText('0 % of BMI');
});
