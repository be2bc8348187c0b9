/** Kiosk mode in the browser: turned on by kiosk.json (or ?kiosk), touch-sized controls with no
 * file controls, context menu, selection or drag; "Next person" and the idle prompt forget the
 * person: the page after it is a fresh load's, and no storage holds anything of them. */
import type { Page } from '@playwright/test';
import { expect, idle, openApp, test } from './guard';

async function kioskFile(page: Page, body: unknown): Promise<void> {
  await page.route('**/kiosk.json', (route) => route.fulfill({ status: 200, contentType: 'application/json',
    body: typeof body === 'string' ? body : JSON.stringify(body) }));
}

/** What the page shows, read through the test hook, once the link follows the body shown. */
async function pageState(page: Page) {
  await page.waitForFunction(() => location.hash.includes('z='));
  return page.evaluate(() => {
    const hook = window.__tailorme!;
    const skin = hook.skinVertices();
    return { state: hook.state(), readouts: hook.readouts(), skinHead: skin.slice(0, 300), skinLength: skin.length,
      hash: location.hash, undo: (document.querySelector('#undo') as HTMLButtonElement).disabled,
      scanResult: document.querySelector('.scan-panel .scan-result')?.checkVisibility() ?? false };
  });
}

/** What the origin stores: every key, database and cache entry. */
async function storage(page: Page) {
  return page.evaluate(async () => {
    const cacheEntries: Record<string, string[]> = {};
    for (const name of await caches.keys()) cacheEntries[name] = (await (await caches.open(name)).keys()).map((r) => new URL(r.url).pathname);
    return { local: Object.keys(localStorage), session: Object.keys(sessionStorage),
      databases: (await indexedDB.databases()).map((d) => d.name), caches: cacheEntries };
  });
}

async function leaveSomethingOfThePerson(page: Page): Promise<void> {
  await page.evaluate(async () => {
    localStorage.setItem('study-participant', 'P-017');
    sessionStorage.setItem('scan-name', 'female-a.obj');
    await new Promise<void>((resolve, reject) => {
      const open = indexedDB.open('study-session', 1);
      open.onupgradeneeded = () => open.result.createObjectStore('trials');
      open.onsuccess = () => {
        const tx = open.result.transaction('trials', 'readwrite');
        tx.objectStore('trials').put({ trial: 1, response: 'thinner' }, 1);
        tx.oncomplete = () => {
          open.result.close();
          resolve();
        };
      };
      open.onerror = () => reject(open.error);
    });
    await (await caches.open('person-scan')).put('/person/scan.obj', new Response('v 0 0 0'));
    // Named as the service worker's app cache: kept (it holds only the app's files).
    await (await caches.open('tailorme-app-kept')).put('/index.html', new Response('<!doctype html>'));
  });
}

/** Waits for the page loaded afresh after a reset (a mark left on the old page is gone). */
async function afterFreshLoad(page: Page): Promise<void> {
  await page.waitForFunction(() => !(window as unknown as { oldPage?: boolean }).oldPage && window.__tailorme !== undefined,
    null, { timeout: 60_000 });
  await idle(page);
}

const markOldPage = (page: Page) => page.evaluate(() => {
  (window as unknown as { oldPage?: boolean }).oldPage = true;
});

async function editArm(page: Page): Promise<void> {
  const slider = page.locator('[data-latent=arm_length] input[type=range]');
  await slider.focus();
  for (let i = 0; i < 10; i++) await slider.press('ArrowRight');
  await idle(page);
  await page.waitForFunction(() => location.hash.includes('z='));
}

test('kiosk.json turns kiosk mode on: its language, touch-sized controls apart from one another, no file controls, no context menu, selection or drag', async ({ page }) => {
  await kioskFile(page, { enabled: true, language: 'de' });
  await page.addInitScript(() => {
    const calls = { count: 0 };
    (window as unknown as { fullscreenCalls: typeof calls }).fullscreenCalls = calls;
    const original = Element.prototype.requestFullscreen;
    Element.prototype.requestFullscreen = function (this: Element, options?: FullscreenOptions) {
      calls.count++;
      return original.call(this, options);
    };
  });
  await openApp(page);
  await expect(page.locator('html')).toHaveClass(/kiosk/);
  await expect(page.locator('html')).toHaveAttribute('lang', 'de');
  await expect(page.locator('#next-person')).toHaveText('Nächste Person');
  await expect(page.locator('section.files')).toBeHidden();
  await expect(page.locator('#export')).toBeHidden();
  await expect(page.locator('.scan-panel .scan-drop')).toBeHidden();
  expect(await page.locator('input[type=file]').evaluateAll((inputs) => inputs.every((i) => (i as HTMLInputElement).disabled && !i.checkVisibility())))
    .toBe(true);

  const targets = await page.evaluate(() => {
    const selector = 'button, select, input:not([type=checkbox]):not([type=radio]):not([type=file]), label:has(> input[type=checkbox]), '
      + 'label:has(> input[type=radio]), [role=tab], a[href], summary';
    const elements = [...document.querySelectorAll<HTMLElement>(selector)].filter((e) => e.checkVisibility());
    return elements.map((e, i) => {
      const r = e.getBoundingClientRect();
      const inside = elements.map((o, j) => (j !== i && (o.contains(e) || e.contains(o)) ? j : -1)).filter((j) => j >= 0);
      return { name: `${e.tagName.toLowerCase()}${e.id ? `#${e.id}` : ''} "${(e.textContent ?? '').trim().slice(0, 24)}"`, x: r.x, y: r.y, w: r.width, h: r.height, inside };
    });
  });
  expect(targets.length).toBeGreaterThan(30);
  const small = targets.filter((t) => t.w < 44 || t.h < 44).map((t) => `${t.name} ${t.w.toFixed(0)} × ${t.h.toFixed(0)}`);
  expect(small, 'controls smaller than 44 × 44 CSS px').toEqual([]);
  const overlapping: string[] = [];
  targets.forEach((a, i) => targets.forEach((b, j) => {
    if (j <= i || a.inside.includes(j)) return;
    const dx = Math.min(a.x + a.w, b.x + b.w) - Math.max(a.x, b.x);
    const dy = Math.min(a.y + a.h, b.y + b.h) - Math.max(a.y, b.y);
    if (dx > 0 && dy > 0) overlapping.push(`${a.name} / ${b.name}`);
  }));
  expect(overlapping, 'controls that overlap').toEqual([]);

  const prevented = await page.evaluate(() => {
    const fire = (target: Element, event: Event): boolean => {
      target.dispatchEvent(event);
      return event.defaultPrevented;
    };
    const canvas = document.querySelector('#viewport canvas')!;
    return {
      contextmenu: fire(canvas, new MouseEvent('contextmenu', { bubbles: true, cancelable: true })),
      dragstart: fire(canvas, new DragEvent('dragstart', { bubbles: true, cancelable: true })),
      selectstart: fire(document.querySelector('h1')!, new Event('selectstart', { bubbles: true, cancelable: true })),
      drop: fire(document.querySelector('.scan-panel')!, new DragEvent('drop', { bubbles: true, cancelable: true })),
      save: fire(document.body, new KeyboardEvent('keydown', { key: 's', ctrlKey: true, bubbles: true, cancelable: true })),
      userSelect: getComputedStyle(document.body).userSelect,
    };
  });
  expect(prevented).toEqual({ contextmenu: true, dragstart: true, selectstart: true, drop: true, save: true, userSelect: 'none' });

  // Fullscreen is asked for on the first touch (a browser may refuse it; the page carries on).
  await page.locator('[data-view=side]').click();
  expect(await page.evaluate(() => (window as unknown as { fullscreenCalls: { count: number } }).fullscreenCalls.count)).toBeGreaterThanOrEqual(1);
  await page.screenshot({ path: 'test-results/screenshots/kiosk-de.png' });
});

test('the shipped kiosk.json leaves kiosk mode off, and ?kiosk turns it on', async ({ page }) => {
  await openApp(page);
  await expect(page.locator('html')).not.toHaveClass(/kiosk/);
  await expect(page.locator('#next-person')).toHaveCount(0);
  await expect(page.locator('#export')).toBeVisible();
  await openApp(page, '/?kiosk');
  await expect(page.locator('html')).toHaveClass(/kiosk/);
  await expect(page.locator('#next-person')).toHaveText('Next person');
  await expect(page.locator('#export')).toBeHidden();
});

test('a broken kiosk.json is named on the page field by field, and kiosk mode stays on', async ({ page }) => {
  await kioskFile(page, { enabled: true, idleTimeoutS: 'soon', views: ['edit', 'files'], colour: 'blue' });
  await openApp(page);
  const problems = page.locator('.kiosk-problems');
  await expect(problems).toBeVisible();
  await expect(problems).toContainText('kiosk.json');
  await expect(problems).toContainText('"idleTimeoutS" is "soon"');
  await expect(problems).toContainText('"colour" is not a field');
  await expect(problems).toContainText('"files"');
  await expect(page.locator('html')).toHaveClass(/kiosk/);
  await expect(page.locator('section.random')).toBeHidden();
  await expect(page.locator('.tabs')).toBeVisible();

  await kioskFile(page, '{"enabled": tr');
  await openApp(page);
  await expect(page.locator('.kiosk-problems')).toContainText('not JSON');
  await expect(page.locator('html')).toHaveClass(/kiosk/);
});

test('Next person forgets the person: the page equals a fresh load, and no storage holds anything of them', async ({ page }) => {
  test.setTimeout(240_000);
  await kioskFile(page, { enabled: true });
  await openApp(page);
  const fresh = await pageState(page);

  await editArm(page);
  await page.evaluate(() => window.__tailorme!.scan.fitExample('female-a.obj'));
  await idle(page);
  await leaveSomethingOfThePerson(page);
  const person = await pageState(page);
  expect(person.state.code).not.toEqual(fresh.state.code);
  expect(person.scanResult).toBe(true);
  expect(person.hash).not.toBe(fresh.hash);

  // Cancel keeps everything.
  await page.locator('#next-person').click();
  const dialog = page.locator('.kiosk-next-dialog');
  await expect(dialog).toBeVisible();
  await dialog.getByRole('button', { name: 'Cancel' }).click();
  await expect(dialog).toBeHidden();
  expect((await pageState(page)).state).toEqual(person.state);

  // The person chose German; the next one starts in the kiosk's language again.
  await page.locator('#language').selectOption('de');
  await expect(page.locator('html')).toHaveAttribute('lang', 'de');
  await expect(page.locator('#next-person')).toHaveText('Nächste Person');
  await expect.poll(() => new URL(page.url()).searchParams.get('lang')).toBe('de');
  await markOldPage(page);
  const loaded: string[] = [];
  page.on('framenavigated', (frame) => {
    if (frame === page.mainFrame()) loaded.push(frame.url());
  });
  // The language switch rewrites the address within the document; wait out the link writer's
  // delay, and let every navigation event the browser sent before now arrive, before counting.
  await page.evaluate(() => new Promise((resolve) => setTimeout(resolve, 600)));
  loaded.length = 0;
  await page.locator('#next-person').click();
  await dialog.getByRole('button', { name: 'Neu beginnen' }).click();
  await afterFreshLoad(page);
  await expect(page.locator('html')).toHaveAttribute('lang', 'en');
  expect(new URL(page.url()).searchParams.has('lang')).toBe(false);
  // The page loaded afresh without the person's link, and then wrote the mean body's.
  expect(loaded.length).toBeGreaterThan(0);
  expect(loaded[0]).not.toContain('#');
  expect(await pageState(page)).toEqual(fresh);
  expect(await storage(page)).toEqual({ local: [], session: [], databases: [], caches: { 'tailorme-app-kept': ['/index.html'] } });
});

test('idle: "Still there?" counts down, a touch keeps the person, and without one the page forgets', async ({ page }) => {
  test.setTimeout(180_000);
  await kioskFile(page, { enabled: true, idleTimeoutS: 10, idlePromptS: 5 });
  await openApp(page);
  const fresh = await pageState(page);
  await editArm(page);
  await leaveSomethingOfThePerson(page);
  const edited = await pageState(page);

  const prompt = page.locator('.kiosk-idle-dialog');
  await expect(prompt).toBeVisible({ timeout: 20_000 });
  await expect(prompt).toContainText('Still there?');
  await expect(prompt.locator('.kiosk-countdown')).toContainText(/in [1-5] s\./);
  const first = Number(await prompt.locator('.kiosk-countdown').getAttribute('data-seconds'));
  await expect.poll(async () => Number(await prompt.locator('.kiosk-countdown').getAttribute('data-seconds'))).toBeLessThan(first);
  // Any touch or pointer movement counts (the button says so in words).
  await expect(prompt.getByRole('button', { name: 'I am still here' })).toBeVisible();
  await page.mouse.move(200, 300);
  await page.mouse.move(220, 320);
  await expect(prompt).toBeHidden();
  expect((await pageState(page)).state).toEqual(edited.state);

  await markOldPage(page);
  await expect(prompt).toBeVisible({ timeout: 20_000 });
  await afterFreshLoad(page);
  expect(await pageState(page)).toEqual(fresh);
  expect(await storage(page)).toEqual({ local: [], session: [], databases: [], caches: { 'tailorme-app-kept': ['/index.html'] } });
});

test.describe('touch', () => {
  test.use({ hasTouch: true });

  /** A touch gesture on the view: each finger moves from its start to its end in steps. */
  async function gesture(page: Page, fingers: { from: [number, number]; to: [number, number] }[]): Promise<void> {
    const cdp = await page.context().newCDPSession(page);
    const at = (t: number) => fingers.map((f, id) => ({ x: f.from[0] + (f.to[0] - f.from[0]) * t, y: f.from[1] + (f.to[1] - f.from[1]) * t, id }));
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: at(0) });
    for (let step = 1; step <= 10; step++) await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: at(step / 10) });
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
    await cdp.detach();
  }

  const view = async (page: Page): Promise<Buffer> => {
    await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
    return page.locator('#viewport canvas').screenshot();
  };

  test('one finger turns the body, two fingers zoom it, and the page itself never zooms', async ({ page }) => {
    await kioskFile(page, { enabled: true });
    await openApp(page);
    const box = (await page.locator('#viewport canvas').boundingBox())!;
    const cx = box.x + box.width / 2;
    const cy = box.y + box.height / 2;
    await page.evaluate(() => window.__tailorme!.whenBonesReady());
    const start = await view(page);
    // Without a gesture the view stays as it is (so a change below is the gesture's).
    expect((await view(page)).equals(start)).toBe(true);
    await gesture(page, [{ from: [cx - 100, cy], to: [cx + 100, cy] }]);
    const turned = await view(page);
    expect(turned.equals(start), 'one-finger drag changed the view').toBe(false);
    await page.locator('[data-view=front]').click();
    const front = await view(page);
    await gesture(page, [{ from: [cx - 40, cy], to: [cx - 160, cy] }, { from: [cx + 40, cy], to: [cx + 160, cy] }]);
    const zoomed = await view(page);
    expect(zoomed.equals(front), 'two-finger spread changed the view').toBe(false);
    expect(await page.evaluate(() => window.visualViewport?.scale ?? 1)).toBe(1);
    // Neither gesture is an edit of the body.
    expect((await page.evaluate(() => window.__tailorme!.state())).code).toEqual(await page.evaluate(() => window.__tailorme!.meanCode()));
  });
});
