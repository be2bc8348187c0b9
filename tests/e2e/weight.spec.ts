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

// On a fitted scan the dial measures the person as shown (the scan plus the decoder's change,
// Eq. 11, post-processed): her BMI changes by the percentage asked. The person is female-c
// (1.55 m, BMI 19.3), whom −15 % keeps inside the population the model was trained on; female-a
// (1.87 m, BMI 13.65 as fitted) goes to BMI 11.50, below its thinnest body (12.86), where the
// decoder extrapolates and her stature as shown moved by 4.4 mm. Her skeleton wrap is the
// same at every dial value (the first soft-tissue edit of a fit keeps the wrap instead of the skin,
// so it is compared between two dial values).
test('the weight dial on a fitted scan: −15 % of the person\'s BMI, her skeleton wrap kept', async ({ page }) => {
  await openApp(page);
  await page.evaluate(() => window.__tailorme!.scan.fitExample('female-c-mm.obj'));
  await idle(page);
  const before = await readouts(page);
  await page.evaluate(() => window.__tailorme!.weight(-5, true));
  await idle(page);
  const wrapAtMinus5 = await page.evaluate(() => window.__tailorme!.skeletonWrapVertices());
  const { outcome } = await page.evaluate(() => window.__tailorme!.weight(-15));
  await idle(page);
  const after = await readouts(page);
  const change = 100 * (after.bmi / before.bmi - 1);
  console.log(`person: BMI ${before.bmi.toFixed(2)} → ${after.bmi.toFixed(2)} kg/m² (${change.toFixed(2)} %, the dial's own ${outcome.reachedPercent.toFixed(2)} %), stature ${(10 * (after.heightCm - before.heightCm)).toFixed(2)} mm`);
  expect(Math.abs(change + 15)).toBeLessThan(1);
  expect(Math.abs(after.heightCm - before.heightCm)).toBeLessThan(0.2);
  const wrapAfter = await page.evaluate(() => window.__tailorme!.skeletonWrapVertices());
  expect(maxAbsDifference(wrapAtMinus5, wrapAfter)).toBe(0);
});
