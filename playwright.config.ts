/** Playwright with Debian's Chromium (never `playwright install`): software WebGL through
 * SwiftShader, the production build served by `vite preview` on 127.0.0.1. */
import { defineConfig } from '@playwright/test';

/** Another port (E2E_PORT) lets two checkouts run their suites side by side. */
const port = Number(process.env.E2E_PORT ?? 4173);

export const chromiumArgs = [
  '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
  '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];

export default defineConfig({
  testDir: 'tests/e2e',
  outputDir: 'test-results/playwright',
  timeout: 120_000,
  expect: { timeout: 30_000 },
  workers: 1,
  retries: 0,
  reporter: [['list']],
  use: {
    baseURL: `http://127.0.0.1:${port}/`,
    browserName: 'chromium',
    viewport: { width: 1280, height: 800 },
    acceptDownloads: true,
    serviceWorkers: 'block',
    launchOptions: { executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium', args: chromiumArgs },
  },
  // Service workers are blocked but for the offline test, which needs one (and a fresh context).
  projects: [
    { name: 'chromium', testIgnore: /offline\.spec\.ts$/ },
    { name: 'offline', testMatch: /offline\.spec\.ts$/, use: { serviceWorkers: 'allow' } },
  ],
  webServer: {
    command: `npx vite preview --port ${port} --strictPort`,
    url: `http://127.0.0.1:${port}/`,
    reuseExistingServer: false,
    timeout: 60_000,
  },
});
