/** Hostile and unlucky input, as users gave it: links and state files with absurd values, a
 * model switch while a body is decoded, settled or fitted. Each gives a message and a body that
 * is the decode of one valid state of one model; no console or page error (the guard). */
import { readFileSync } from 'node:fs';
import type { Page } from '@playwright/test';
import type { ModelInfo } from '../../src/model/bundleTypes';
import { codeInRange } from '../unit/latentChecks';
import { encodeStateHash } from '../../src/ui/urlState';
import { expect, idle, maxAbsDifference, openApp, readouts, test } from './guard';

const info = (sex: 'female' | 'male'): ModelInfo => JSON.parse(readFileSync(`public/models/${sex}/model.json`, 'utf8'));
const female = info('female');
const male = info('male');

/** A link whose latent `index` is `value` (float32 in the link, as the app writes it). */
function linkWith(index: number, value: number, density = 1010, code = female.mean_code): string {
  return encodeStateHash({ sex: 'female', code: code.map((v, i) => (i === index ? value : v)), densityKgPerM3: density });
}

/** The body shown is a decode of a valid state: code in the model's range, readouts of a person. */
async function expectValidBody(page: Page): Promise<void> {
  await idle(page);
  const state = await page.evaluate(() => window.__tailorme!.state());
  expect(codeInRange(state.code, info(state.sex).latents), 'the code shown lies in the model\'s range').toBe(true);
  expect(state.densityKgPerM3).toBeGreaterThanOrEqual(900);
  expect(state.densityKgPerM3).toBeLessThanOrEqual(1100);
  const values = await readouts(page);
  expect(values.heightCm).toBeGreaterThan(100);
  expect(values.heightCm).toBeLessThan(250);
  expect(values.massKg).toBeGreaterThan(10); // a 1.2 m scan weighs about 17 kg
  expect(values.bmi).toBeGreaterThan(8);
  expect(values.bmi).toBeLessThan(90);
  for (const cm of Object.values(values.measurementsCm)) expect(Number.isFinite(cm)).toBe(true);
  const skin = await page.evaluate(() => window.__tailorme!.skinVertices());
  expect(skin.every((v) => Number.isFinite(v) && Math.abs(v) < 3)).toBe(true);
  await expect(page.locator('#collision-status')).not.toContainText('failed');
}

/** After a switch to the male model: its mean body is shown, valid, and the same layers as a
 * fresh page of that state (one state of one model, nothing of the other mixed in). */
async function expectMaleMeanAsFreshLoad(page: Page): Promise<void> {
  await idle(page);
  await page.evaluate(() => window.__tailorme!.whenBonesReady());
  const state = await page.evaluate(() => window.__tailorme!.state());
  expect(state.sex).toBe('male');
  expect(state.code).toEqual(male.mean_code);
  await expectValidBody(page);
  const shown = await page.evaluate(() => window.__tailorme!.skinVertices());
  const bones = await page.evaluate(() => window.__tailorme!.boneVertices());
  await page.goto(`/${encodeStateHash(state)}`);
  await page.waitForFunction(() => window.__tailorme !== undefined);
  await idle(page);
  await page.evaluate(() => window.__tailorme!.whenBonesReady());
  expect(maxAbsDifference(await page.evaluate(() => window.__tailorme!.skinVertices()), shown)).toBeLessThan(1e-5);
  expect(maxAbsDifference(await page.evaluate(() => window.__tailorme!.boneVertices()), bones)).toBeLessThan(1e-5);
}

const notice = (page: Page) => page.locator('#notice');

test('links with absurd latents are clamped or refused with a message; later bodies are processed afresh', async ({ page }) => {
  test.setTimeout(180_000);
  // Opened from the link itself: 50 in one latent is clamped to the range and said.
  await openApp(page, `/${linkWith(3, 50)}`);
  await expect(notice(page)).toContainText('The link: 1 latent lay outside the model\'s range');
  await expect(notice(page)).toContainText('clamped');
  await expectValidBody(page);
  // Followed while the page is open: each value, then the body must be valid.
  const cases: [string, RegExp][] = [
    [linkWith(3, -1e6), /outside the model's range .* clamped/],
    [linkWith(5, 3.4e38), /outside the model's range .* clamped/],
    [linkWith(5, 1e308), /latent \S+ is Infinity.*not used; the body shown is unchanged/], // float32 in the link
    [linkWith(8, NaN), /latent \S+ is NaN.*not used; the body shown is unchanged/],
    [encodeStateHash({ sex: 'female', code: female.mean_code.slice(0, 87), densityKgPerM3: 1010 }), /code of 87 values, the female model has 103.*unchanged/],
    ['#v=1&sex=female&density=1010&z=%%%', /could not be read .*unchanged/],
    [linkWith(-1, 0, -5), /density of -5 kg\/m³ is outside the 900–1100/],
    [linkWith(-1, 0, 0), /density of 0 kg\/m³ is outside/],
    [linkWith(-1, 0, 1e308), /density of 1\.00e\+308 kg\/m³ is outside/],
  ];
  for (const [hash, message] of cases) {
    await page.evaluate((h) => { location.hash = h; }, hash);
    await expect(notice(page)).toContainText(message);
    await expectValidBody(page);
  }
  // A valid link afterwards, density included (it used to be ignored until a reload).
  const valid = encodeStateHash({ sex: 'female', code: female.mean_code.map((v, i) => (i === 60 ? v + 0.5 : v)), densityKgPerM3: 1050 });
  await page.evaluate((h) => { location.hash = h; }, valid);
  await idle(page);
  await page.evaluate(() => window.__tailorme!.whenBonesReady());
  expect((await readouts(page)).densityKgPerM3).toBe(1050);
  await expectValidBody(page);
  await page.locator('#reset').click();
  await idle(page);
  await page.evaluate(() => window.__tailorme!.whenBonesReady());
  await expectValidBody(page);
});

test('state files with absurd values are refused or clamped, and a later valid file loads', async ({ page }) => {
  test.setTimeout(120_000);
  await openApp(page);
  const before = await page.evaluate(() => window.__tailorme!.skinVertices().slice(0, 30));
  const latents = Object.fromEntries(female.latents.map((l) => [l.name, female.mean_code[l.index]]));
  const file = (values: Record<string, unknown>, density: unknown = 1010): string =>
    JSON.stringify({ format: 'tailorme-state', version: 1, sex: 'female', density_kg_per_m3: density, latents: { ...latents, ...values } });
  const load = (text: string) => page.locator('#load-state').setInputFiles({ name: 'state.json', mimeType: 'application/json', buffer: Buffer.from(text) });
  const name = female.latents[10].name;
  await load(file({ [name]: 1e308 }).replace('1e+308', '1e309')); // JSON's Infinity
  await expect(notice(page)).toContainText(/The state file: latent .* is Infinity.*unchanged/);
  expect(await page.evaluate(() => window.__tailorme!.skinVertices().slice(0, 30))).toEqual(before);
  await load(file({ [name]: 'fifty' }));
  await expect(notice(page)).toContainText(/is NaN.*unchanged/);
  await load('{"format": "tailorme-state", ');
  await expect(notice(page)).toContainText('The state file was not used (the file is not JSON)');
  await load(file({ [name]: 1e308 }));
  await expect(notice(page)).toContainText(/1 latent lay outside the model's range .* clamped/);
  await expectValidBody(page);
  await load(file({}, -5));
  await expect(notice(page)).toContainText('density of -5 kg/m³ is outside');
  await expectValidBody(page);
  // A valid file afterwards: no notice, and the test hook's waits resolve (no old error sticks).
  await load(file({ [name]: female.mean_code[10] + 0.3 }, 1000));
  await expect(notice(page)).toBeHidden();
  await expectValidBody(page);
  expect((await readouts(page)).densityKgPerM3).toBe(1000);
});

test('switching the model while a body decodes and settles shows one model\'s body, the same as a fresh load of that state', async ({ page }) => {
  test.setTimeout(120_000);
  await openApp(page);
  const codes = await page.evaluate(() => window.__tailorme!.scan.randomCodes(3, 2.5, 7));
  // Edits in flight (decode, then the collision step once they settle), then the switch.
  await page.evaluate(async (list) => {
    const hook = window.__tailorme!;
    for (const code of list) void hook.timeDecode(code).catch(() => {});
    await new Promise((resolve) => setTimeout(resolve, 30));
  }, codes);
  await page.locator('#sex-male').check();
  await expectMaleMeanAsFreshLoad(page);
});

test('switching the model while a scan is fitted drops the fit with a message and shows the other model\'s own body', async ({ page }) => {
  test.setTimeout(180_000);
  const panel = await openScanPanel(page);
  await expect(panel.getByRole('button', { name: 'Try an example' })).toBeEnabled();
  // The fit starts (the example is read, the fit graphs load); a second file meanwhile is
  // said to be waiting, not silently dropped; then the switch, before the fit can end.
  await panel.getByRole('button', { name: 'Try an example' }).click();
  await panel.locator('.scan-drop').dispatchEvent('drop', { dataTransfer: await page.evaluateHandle(() => {
    const data = new DataTransfer();
    data.items.add(new File(['v 0 0 0\n'], 'second.obj', { type: 'text/plain' }));
    return data;
  }) });
  await expect(panel.locator('.scan-error')).toContainText('second.obj was not read: female-a.obj is being fitted');
  await page.locator('#sex-male').check();
  await expect(panel.locator('.scan-error')).toContainText('was stopped and dropped: the model was switched from female to male', { timeout: 60_000 });
  await expect(panel.locator('.scan-result')).toBeHidden();
  await expectMaleMeanAsFreshLoad(page);
});

/** The example scan's vertex lines, and the rest of the file (faces), for moved copies. */
function exampleScan(): { vertices: number[][]; rest: string[] } {
  const lines = readFileSync('public/examples/female-a.obj', 'utf8').split('\n');
  const vertices: number[][] = [];
  const rest: string[] = [];
  for (const line of lines) {
    if (line.startsWith('v ')) vertices.push(line.slice(2).trim().split(/\s+/).map(Number));
    else rest.push(line);
  }
  return { vertices, rest };
}

function objText(vertices: number[][], rest: string[]): string {
  return [...vertices.map((v) => `v ${v.map((x) => x.toFixed(6)).join(' ')}`), ...rest].join('\n');
}

/** A rotation of `degrees` about an axis, then a translation. */
function moved(vertices: number[][], axis: 'x' | 'y' | 'z', degrees: number, offset: number[] = [0, 0, 0], scale = 1): number[][] {
  const c = Math.cos((degrees * Math.PI) / 180), s = Math.sin((degrees * Math.PI) / 180);
  return vertices.map(([x, y, z]) => {
    const p = axis === 'z' ? [c * x - s * y, s * x + c * y, z] : axis === 'x' ? [x, c * y - s * z, s * y + c * z] : [c * x + s * z, y, -s * x + c * z];
    return p.map((v, i) => scale * v + offset[i]);
  });
}

/** Chooses a file in the panel as a user does and waits for the panel to finish with it. */
async function fitFile(page: Page, name: string, content: string | Buffer): Promise<void> {
  const panel = page.locator('.scan-panel');
  await panel.locator('input[type=file]').setInputFiles({ name, mimeType: 'application/octet-stream',
    buffer: typeof content === 'string' ? Buffer.from(content) : content });
  await expect(panel.locator('progress')).toBeHidden({ timeout: 120_000 });
  await idle(page);
}

async function openScanPanel(page: Page) {
  await openApp(page);
  const panel = page.locator('.scan-panel');
  await panel.scrollIntoViewIfNeeded();
  return panel;
}

const resultMm = async (page: Page): Promise<number> => Number(await page.locator('.scan-panel .scan-result').getAttribute('data-mae-mm'));

test('a scan fits to the same body wherever it is: turned, upside down, on the floor, in mm, or mirrored', async ({ page }) => {
  test.setTimeout(420_000);
  const panel = await openScanPanel(page);
  const { vertices, rest } = exampleScan();
  await fitFile(page, 'as-shipped.obj', objText(vertices, rest));
  await expect(panel.locator('.scan-error')).toBeHidden();
  const reference = await resultMm(page);
  const referenceSkin = await page.evaluate(() => window.__tailorme!.skinVertices());
  const referenceCode = (await page.evaluate(() => window.__tailorme!.state())).code;
  const minZ = Math.min(...vertices.map((v) => v[2]));
  const copies: [string, number[][], RegExp | null][] = [
    ['turned-180.obj', moved(vertices, 'z', 180), null],
    ['upside-down.obj', moved(vertices, 'x', 180), null],
    ['floor-turned-90.obj', moved(vertices, 'z', 90, [0.4, -1.2, -minZ]), null],
    ['y-up-mm.obj', moved(vertices, 'x', -90, [12, 30, -5], 1000), null],
    ['mirrored.obj', vertices.map(([x, y, z]) => [-x, y, z]), /mirrored/],
  ];
  for (const [name, copy, note] of copies) {
    await fitFile(page, name, objText(copy, rest));
    await expect(panel.locator('.scan-error')).toBeHidden();
    if (note) await expect(panel.locator('.scan-status')).toContainText(note);
    const mm = await resultMm(page);
    const skin = await page.evaluate(() => window.__tailorme!.skinVertices());
    let sum = 0;
    for (let i = 0; i < skin.length; i += 3) sum += Math.hypot(skin[i] - referenceSkin[i], skin[i + 1] - referenceSkin[i + 1], skin[i + 2] - referenceSkin[i + 2]);
    const meanMm = (1000 * sum) / (skin.length / 3);
    console.log(`${name}: skin error ${mm.toFixed(3)} mm (as shipped ${reference.toFixed(3)}), person ${meanMm.toFixed(4)} mm from the as-shipped fit`);
    expect(Math.abs(mm - reference)).toBeLessThan(0.1);
    expect(meanMm).toBeLessThan(0.1);
    expect(maxAbsDifference([...(await page.evaluate(() => window.__tailorme!.state())).code], [...referenceCode])).toBeLessThan(0.05);
    await expectValidBody(page);
  }
});

test('a shuffled scan is refused before fitting; bodies outside the model\'s range and poor fits are said', async ({ page }) => {
  test.setTimeout(300_000);
  const panel = await openScanPanel(page);
  const { vertices, rest } = exampleScan();
  const before = await page.evaluate(() => window.__tailorme!.skinVertices().slice(0, 30));
  // The right vertex count in another order (a seeded shuffle).
  let seed = 1;
  const random = (): number => ((seed = (seed * 16807) % 2147483647) / 2147483647);
  const shuffled = vertices.slice();
  for (let i = shuffled.length - 1; i > 0; i--) {
    const j = Math.floor(random() * (i + 1));
    [shuffled[i], shuffled[j]] = [shuffled[j], shuffled[i]];
  }
  await fitFile(page, 'shuffled.obj', objText(shuffled, rest.filter((l) => !l.startsWith('f '))));
  await expect(panel.locator('.scan-error')).toContainText(/not in the template's order.*register/);
  expect(await page.evaluate(() => window.__tailorme!.skinVertices().slice(0, 30))).toEqual(before);
  // Faces naming vertices the scan does not have.
  await fitFile(page, 'bad-faces.obj', objText(vertices, [...rest, 'f 1 2 99999']));
  await expect(panel.locator('.scan-error')).toContainText('refers to vertex 99,999');
  // The example scaled to 1.2 m and to 2.4 m: fitted, with the range and the fit's quality said.
  const zs = vertices.map((v) => v[2]);
  const height = Math.max(...zs) - Math.min(...zs);
  for (const target of [1.2, 2.4]) {
    await fitFile(page, `scaled-${target}.obj`, objText(vertices.map((v) => v.map((x) => (x * target) / height)), rest));
    await expect(panel.locator('.scan-error')).toBeHidden();
    const quality = panel.locator('.scan-quality');
    await expect(quality).toContainText('Outside the model\'s range');
    await expect(quality).toContainText(/covers \d+\.\d–\d+\.\d cm/);
    console.log(`scaled to ${target} m: ${await panel.locator('.scan-result').textContent()} | ${await quality.textContent()}`);
    expect(await quality.getAttribute('data-level')).not.toBe('good');
    await expectValidBody(page);
  }
});

test('a male scan fitted by the female model is said to fit poorly, naming the other model', async ({ page }) => {
  test.setTimeout(180_000);
  const panel = await openScanPanel(page);
  await fitFile(page, 'male-b.ply', readFileSync('public/examples/male-b.ply'));
  const quality = panel.locator('.scan-quality');
  console.log(`male scan, female model: ${await panel.locator('.scan-result').textContent()} | ${await quality.textContent()}`);
  await expect(quality).toContainText(/male body.*\(this is the female model\)/);
  await expectValidBody(page);
});
