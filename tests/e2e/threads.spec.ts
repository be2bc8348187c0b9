import { expect, maxAbsDifference, openApp, test } from './guard';

/** ORT's pthreads once hung session creation (they ran the model worker's own message handler).
 * With two threads asked for on the isolated page, the body must load and decode exactly as with
 * one; timings belong to `npm run bench -- --threads 2`, not here. */
test('two ORT threads on the cross-origin isolated page decode the same body as one', async ({ page }) => {
  await openApp(page, '/?threads=1');
  const one = await page.evaluate(() => ({ info: window.__tailorme!.info(), skin: window.__tailorme!.skinVertices() }));
  expect(one.info.threads).toBe(1);
  await openApp(page, '/?threads=2');
  const two = await page.evaluate(() => ({ info: window.__tailorme!.info(), skin: window.__tailorme!.skinVertices(),
    isolated: self.crossOriginIsolated, cores: navigator.hardwareConcurrency }));
  expect(two.isolated).toBe(true);
  expect(two.info.threads).toBe(Math.min(2, two.cores)); // never more threads than cores
  expect(two.info.threadsNote).toContain('2 asked');
  expect(maxAbsDifference(one.skin, two.skin)).toBeLessThan(1e-5);
});
