import type { Page } from '@playwright/test';
import { expect, idle, openApp, test } from './guard';

/** The view's pixel at (x, y), fractions of the canvas from its bottom-left corner, in the frame
 * that a camera preset asks for: read in the same animation frame, right after the view drew it. */
async function pixelOfNextFrame(page: Page, x: number, y: number): Promise<number[]> {
  return page.evaluate(({ x, y }) => new Promise<number[]>((resolve) => {
    const canvas = document.querySelector<HTMLCanvasElement>('#viewport canvas')!;
    const gl = canvas.getContext('webgl2')!;
    document.querySelector<HTMLButtonElement>('[data-view=front]')!.click();
    requestAnimationFrame(() => {
      const pixel = new Uint8Array(4);
      gl.readPixels(Math.floor(x * gl.drawingBufferWidth), Math.floor(y * gl.drawingBufferHeight), 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      resolve(Array.from(pixel));
    });
  }), { x, y });
}

const reddish = ([r, , b]: number[]): boolean => r - b > 30;

test('with software WebGL the view draws without multisampling at one pixel per CSS pixel, and the skin shows opaque and translucent', async ({ page }) => {
  await openApp(page);
  const canvas = await page.evaluate(() => {
    const element = document.querySelector<HTMLCanvasElement>('#viewport canvas')!;
    const gl = element.getContext('webgl2')!;
    const debug = gl.getExtension('WEBGL_debug_renderer_info');
    return { tier: element.dataset.renderTier, antialias: gl.getContextAttributes()!.antialias,
      renderer: debug ? String(gl.getParameter(debug.UNMASKED_RENDERER_WEBGL)) : '',
      buffer: [gl.drawingBufferWidth, gl.drawingBufferHeight], css: [element.clientWidth, element.clientHeight] };
  });
  expect(canvas.renderer).toMatch(/SwiftShader/);
  expect(canvas.tier).toBe('software');
  expect(canvas.antialias).toBe(false);
  expect(canvas.buffer).toEqual(canvas.css);

  // The participant's view: the opaque skin alone, drawn over its own depth pre-pass.
  await page.locator('#show-bones').uncheck();
  await page.locator('[data-opacity="1"]').click();
  await idle(page);
  const background = await pixelOfNextFrame(page, 0.03, 0.5);
  expect(reddish(background), `background ${background}`).toBe(false);
  const opaque = await pixelOfNextFrame(page, 0.5, 0.5);
  expect(reddish(opaque), `opaque skin ${opaque}`).toBe(true);

  // The layered view: the translucent skin over the bones.
  await page.locator('#show-bones').check();
  await page.locator('[data-opacity="0.75"]').click();
  await idle(page);
  const layered = await pixelOfNextFrame(page, 0.5, 0.5);
  expect(reddish(layered), `translucent skin ${layered}`).toBe(true);
  expect(layered).not.toEqual(opaque);
  await page.screenshot({ path: 'test-results/screenshots/view-software-layered.png' });
});
