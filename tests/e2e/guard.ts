/** Every end-to-end test runs under a guard: console errors, page errors, failed requests, CSP
 * violations and any request to another origin fail the test (nothing may leave the device). */
import { test as base, expect, type Page } from '@playwright/test';
import type { TailorMeTestHook } from '../../src/ui/testHook';


export interface Guard {
  problems: string[];
  externalRequests: string[];
}

export const test = base.extend<{ guard: Guard }>({
  guard: [async ({ page, baseURL }, use) => {
    const origin = new URL(baseURL ?? 'http://127.0.0.1:4173/').origin;
    const guard: Guard = { problems: [], externalRequests: [] };
    await page.route('**/*', (route) => {
      const url = route.request().url();
      if (url.startsWith('data:') || url.startsWith('blob:') || new URL(url).origin === origin) return route.continue();
      guard.externalRequests.push(url);
      return route.abort();
    });
    page.on('console', (message) => {
      if (message.type() === 'error') guard.problems.push(`console error: ${message.text()}`);
    });
    page.on('pageerror', (error) => guard.problems.push(`page error: ${error.message}`));
    page.on('requestfailed', (request) => {
      if (!guard.externalRequests.includes(request.url())) {
        guard.problems.push(`request failed: ${request.url()} ${request.failure()?.errorText ?? ''}`);
      }
    });
    await page.addInitScript(() => {
      document.addEventListener('securitypolicyviolation', (event) => {
        console.error(`CSP violation: ${event.violatedDirective} ${event.blockedURI}`);
      });
    });
    await use(guard);
    expect(guard.externalRequests, 'requests that left the origin').toEqual([]);
    expect(guard.problems, 'console errors, page errors, failed requests').toEqual([]);
  }, { auto: true }],
});

export { expect };

/** Opens the app and waits for the first body decoded from the current state. */
export async function openApp(page: Page, path = '/'): Promise<void> {
  await page.goto(path);
  await page.waitForFunction(() => window.__tailorme !== undefined);
  await idle(page);
}

export async function idle(page: Page): Promise<void> {
  await page.evaluate(() => window.__tailorme!.whenIdle());
}

export async function readouts(page: Page): Promise<NonNullable<ReturnType<TailorMeTestHook['readouts']>>> {
  const value = await page.evaluate(() => window.__tailorme!.readouts());
  if (!value) throw new Error('no readouts shown');
  return value;
}

export function maxAbsDifference(a: number[], b: number[]): number {
  expect(a.length).toBe(b.length);
  let worst = 0;
  for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
  return worst;
}
