#!/usr/bin/env node
/** The README's screenshot: the production build (`npm run build`) served by `vite preview`,
 * opened in Debian's Chromium with software WebGL, the body shown with its bones and the skin
 * at the default opacity, saved as docs/screenshot.png.
 * Usage: node scripts/screenshot.mjs [--port 4203] [--out docs/screenshot.png] */
import { spawn } from 'node:child_process';
import { chromium } from '@playwright/test';

const option = (name, fallback) => {
  const at = process.argv.indexOf(name);
  return at >= 0 ? process.argv[at + 1] : fallback;
};
const port = Number(option('--port', '4203'));
const out = option('--out', 'docs/screenshot.png');
const url = `http://127.0.0.1:${port}/`;

const server = spawn('npx', ['vite', 'preview', '--port', String(port), '--strictPort'], { stdio: 'ignore' });
try {
  for (let tries = 0; ; tries++) {
    try {
      if ((await fetch(url)).ok) break;
    } catch { /* not listening yet */ }
    if (tries > 120) throw new Error(`vite preview did not answer on ${url}`);
    await new Promise((resolve) => setTimeout(resolve, 500));
  }
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await page.goto(url);
  await page.locator('#loading').waitFor({ state: 'hidden', timeout: 120_000 });
  // The bones arrive once decoding goes idle; give the view time to draw them.
  await page.waitForTimeout(4000);
  await page.screenshot({ path: out, type: 'png' });
  await browser.close();
  console.log(`wrote ${out}`);
} finally {
  server.kill();
}
