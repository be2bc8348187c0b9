import { readFileSync } from 'node:fs';
import { expect, idle, maxAbsDifference, openApp, readouts, test } from './guard';
import { readGlbPositions } from '../../src/io/glb';
import { decodeInt32 } from '../../src/io/base64';
import type { ModelInfo, TopologyJson } from '../../src/model/bundleTypes';
import { codeSampler, sampleCode, seededUniform } from '../../src/model/latentSpace';
import { pointsOutside, solidContainment } from '../../src/postprocess/containment';
import { encodeStateHash } from '../../src/ui/urlState';

test('the page loads a body with WebGL2, no console error, and a screenshot for review', async ({ page }) => {
  await openApp(page);
  expect(await page.evaluate(() => !!document.createElement('canvas').getContext('webgl2'))).toBe(true);
  await expect(page.locator('#error')).toBeHidden();
  await expect(page.locator('#loading')).toBeHidden();
  await page.evaluate(() => window.__tailorme!.whenBonesReady());
  const values = await readouts(page);
  expect(values.heightCm).toBeGreaterThan(140);
  expect(values.heightCm).toBeLessThan(210);
  expect(Object.keys(values.measurementsCm)).toHaveLength(7);
  expect(values.densityKgPerM3).toBe(1010);
  await expect(page.locator('[data-readout=height]')).toContainText('cm');
  await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
  await page.screenshot({ path: 'test-results/screenshots/app-female.png' });
  await page.locator('[data-opacity="0.5"]').click();
  await page.locator('#show-wrap').check();
  await page.locator('[data-view=side]').click();
  await page.screenshot({ path: 'test-results/screenshots/app-female-side-wrap.png' });
});

test('the page is served cross-origin isolated with a same-origin CSP', async ({ page }) => {
  const response = await page.goto('/');
  const headers = response!.headers();
  expect(headers['content-security-policy']).toContain("connect-src 'self'");
  expect(headers['cross-origin-opener-policy']).toBe('same-origin');
  await page.waitForFunction(() => window.__tailorme !== undefined);
  await idle(page);
});

test('+3 cm on the arm-length slider: arm readout +3 ± 0.5 cm, leg readout within 0.5 cm', async ({ page }) => {
  await openApp(page);
  const before = await readouts(page);
  const slider = page.locator('[data-latent=arm_length] input[type=range]');
  await slider.focus();
  for (let i = 0; i < 30; i++) await slider.press('ArrowRight');
  await idle(page);
  const after = await readouts(page);
  const arm = after.measurementsCm.arm_length - before.measurementsCm.arm_length;
  const leg = after.measurementsCm.leg_length - before.measurementsCm.leg_length;
  console.log(`arm readout ${arm.toFixed(2)} cm, leg readout ${leg.toFixed(2)} cm`);
  expect(Math.abs(arm - 3)).toBeLessThanOrEqual(0.5);
  expect(Math.abs(leg)).toBeLessThanOrEqual(0.5);
});

// The waist slider moves the code along the bundle's edit direction for the waist: soft-tissue
// latents only, so the skeleton wrap and the lengths stay to the bit. At the mean body, where the
// page starts, the direction's gain is about 1.2–1.35 (0.8–1.3 at training bodies; the waist
// input alone gives 0.6 there).
test('+3 cm on the waist slider moves the code along the waist edit direction: waist readout +3 cm ± 50 %, the skeleton wrap and the lengths unchanged', async ({ page }) => {
  await openApp(page);
  await page.locator('#tab-soft').click();
  const info = JSON.parse(readFileSync('public/models/female/model.json', 'utf8')) as ModelInfo;
  const waistLatent = info.latents.find((l) => l.name === 'waist_circumference')!;
  const direction = info.measurement_edit_directions!.waist_circumference as number[];
  const before = await readouts(page);
  const codeBefore = (await page.evaluate(() => window.__tailorme!.state())).code;
  const wrapBefore = await page.evaluate(() => window.__tailorme!.skeletonWrapVertices());
  const slider = page.locator('[data-latent=waist_circumference] input[type=range]');
  await slider.focus();
  for (let i = 0; i < 30; i++) await slider.press('ArrowRight');
  await idle(page);
  const codeAfter = (await page.evaluate(() => window.__tailorme!.state())).code;
  const change = codeAfter[waistLatent.index] - codeBefore[waistLatent.index];
  const changeCm = change * waistLatent.measurement!.std_m * 100; // 3 cm less the start's rounding to 0.1 cm
  expect(Math.abs(changeCm - 3)).toBeLessThanOrEqual(0.1);
  codeAfter.forEach((value, i) => expect(value).toBeCloseTo(codeBefore[i] + direction[i] * change, 9));
  expect(info.latents.filter((l) => l.group === 'soft' && l.kind === 'learned').some((l) => codeAfter[l.index] !== codeBefore[l.index])).toBe(true);
  const after = await readouts(page);
  const waist = after.measurementsCm.waist_circumference - before.measurementsCm.waist_circumference;
  console.log(`waist readout ${waist.toFixed(2)} cm for +${changeCm.toFixed(2)} cm on the slider`);
  expect(Math.abs(waist - changeCm)).toBeLessThanOrEqual(0.5 * changeCm);
  for (const length of ['torso_length', 'arm_length', 'leg_length']) {
    expect(after.measurementsCm[length]).toBe(before.measurementsCm[length]);
  }
  expect(maxAbsDifference(wrapBefore, await page.evaluate(() => window.__tailorme!.skeletonWrapVertices()))).toBe(0);
});

test('a typed centimeter value drives its slider, and undo takes the edit back in one step', async ({ page }) => {
  await openApp(page);
  const typed = page.locator('[data-latent=arm_length] input[type=number]');
  const start = Number(await typed.inputValue());
  await typed.fill((start + 2).toFixed(1));
  await typed.press('Enter');
  await idle(page);
  expect(Number(await page.locator('[data-latent=arm_length] input[type=range]').inputValue())).toBeCloseTo(start + 2, 1);
  await page.locator('#undo').click();
  await idle(page);
  await expect(typed).toHaveValue(start.toFixed(1));
  await page.locator('#redo').click();
  await idle(page);
  await expect(typed).toHaveValue((start + 2).toFixed(1));
});

test('a circumference slider in focus draws its tape line on the body', async ({ page }) => {
  await openApp(page);
  await page.locator('#tab-soft').click();
  await page.locator('[data-latent=waist_circumference] input[type=range]').focus();
  const tape = await page.evaluate(() => window.__tailorme!.tape());
  expect(tape?.name).toBe('waist_circumference');
  expect(tape!.points).toBeGreaterThan(8);
  await page.locator('#tab-skeleton').focus();
  await expect.poll(() => page.evaluate(() => window.__tailorme!.tape())).toBeNull();
});

test('soft-tissue random sampling leaves the skeleton (wrap outside region E) within 1 mm and changes the skin', async ({ page }) => {
  await openApp(page);
  const wrapBefore = await page.evaluate(() => window.__tailorme!.skeletonWrapVertices());
  const skinBefore = await page.evaluate(() => window.__tailorme!.skinVertices());
  expect(wrapBefore.length).toBeGreaterThan(3000);
  await page.locator('#random-group').selectOption('soft');
  await page.locator('#random-spread').selectOption('2');
  await page.locator('#random').click();
  await idle(page);
  const wrapMoved = maxAbsDifference(wrapBefore, await page.evaluate(() => window.__tailorme!.skeletonWrapVertices()));
  const skinMoved = maxAbsDifference(skinBefore, await page.evaluate(() => window.__tailorme!.skinVertices()));
  console.log(`skeleton wrap moved at most ${(wrapMoved * 1000).toFixed(3)} mm, skin ${(skinMoved * 1000).toFixed(1)} mm`);
  expect(skinMoved).toBeGreaterThan(0.002);
  expect(wrapMoved).toBeLessThanOrEqual(0.001);
});

test('soft-tissue random sampling leaves the high-resolution bones of the skeleton proper within 1 mm; skull, hand and foot bones follow the skin', async ({ page }) => {
  await openApp(page);
  await page.evaluate(() => window.__tailorme!.whenBonesReady());
  const before = await page.evaluate(() => window.__tailorme!.boneVertices());
  const inE = await page.evaluate(() => window.__tailorme!.boneRegionE());
  expect(inE).toHaveLength(before.length / 3);
  await page.locator('#random-group').selectOption('soft');
  await page.locator('#random').click();
  await idle(page);
  await page.evaluate(() => window.__tailorme!.whenBonesReady());
  const after = await page.evaluate(() => window.__tailorme!.boneVertices());
  const moved = { skeleton: 0, regionE: 0 };
  let counted = 0;
  for (let b = 0; b < inE.length; b++) {
    const d = Math.hypot(after[3 * b] - before[3 * b], after[3 * b + 1] - before[3 * b + 1], after[3 * b + 2] - before[3 * b + 2]);
    const key = inE[b] ? 'regionE' : 'skeleton';
    moved[key] = Math.max(moved[key], d);
    counted += inE[b];
  }
  console.log(`bones moved at most ${(moved.skeleton * 1000).toFixed(3)} mm (skeleton proper, ${inE.length - counted} vertices), `
    + `${(moved.regionE * 1000).toFixed(1)} mm (tied to head, hands and feet, ${counted})`);
  // Region E (head, hands, feet) is skin at the template offset, and the decoder moves its
  // skin with soft tissue: the bones there go with it, so that they stay inside.
  expect(counted).toBeGreaterThan(1000);
  expect(inE.length - counted).toBeGreaterThan(30_000);
  expect(moved.skeleton).toBeLessThanOrEqual(0.001);
  expect(moved.regionE).toBeGreaterThan(0.001);
});

test('the sex switch loads the other model and back', async ({ page }) => {
  await openApp(page);
  const female = await readouts(page);
  await page.locator('label:has(input[value=male])').click();
  await expect.poll(() => page.evaluate(() => window.__tailorme!.state().sex)).toBe('male');
  await idle(page);
  const male = await readouts(page);
  expect(male.heightCm).not.toBeCloseTo(female.heightCm, 1);
  expect(await page.evaluate(() => window.__tailorme!.skinVertices().length)).toBe(13348 * 3);
  await page.locator('label:has(input[value=female])').click();
  await expect.poll(() => page.evaluate(() => window.__tailorme!.state().sex)).toBe('female');
  await idle(page);
  expect((await readouts(page)).heightCm).toBeCloseTo(female.heightCm, 3);
});

test('exports download files that parse: OBJ skin, GLB of all layers, PLY bones, state JSON', async ({ page }) => {
  await openApp(page);
  await page.evaluate(() => window.__tailorme!.whenBonesReady());
  const download = async (click: () => Promise<void>): Promise<{ name: string; bytes: Buffer }> => {
    const [file] = await Promise.all([page.waitForEvent('download'), click()]);
    return { name: file.suggestedFilename(), bytes: readFileSync((await file.path())!) };
  };
  const exportAs = (layer: string, format: string) => download(async () => {
    await page.locator('#export-layer').selectOption(layer);
    await page.locator('#export-format').selectOption(format);
    await page.locator('#export').click();
  });

  const obj = await exportAs('skin', 'obj');
  expect(obj.name).toBe('tailorme-female-skin.obj');
  const text = obj.bytes.toString('utf8');
  expect(text.split('\n').filter((line) => line.startsWith('v ')).length).toBe(13348);
  const skin = await page.evaluate(() => window.__tailorme!.skinVertices());
  const firstVertex = text.split('\n').find((line) => line.startsWith('v '))!.split(' ').slice(1).map(Number);
  firstVertex.forEach((value, c) => expect(value).toBeCloseTo(skin[c], 6));

  const glb = await exportAs('all', 'glb');
  const positions = readGlbPositions(new Uint8Array(glb.bytes).buffer);
  expect(positions.map((p) => p.length)).toEqual([13348 * 3, 13348 * 3, (await page.evaluate(() => window.__tailorme!.boneVertices().length))]);
  expect(maxAbsDifference(Array.from(positions[0]), skin)).toBe(0);

  const ply = await exportAs('bones', 'ply');
  const header = ply.bytes.subarray(0, 400).toString('latin1');
  expect(header).toMatch(/^ply\nformat binary_little_endian 1.0/);
  expect(header).toContain('element face');

  const state = await download(() => page.locator('#save-state').click());
  const file = JSON.parse(state.bytes.toString('utf8'));
  expect(file.format).toBe('tailorme-state');
  expect(Object.keys(file.latents)).toHaveLength(103);
});

test('the URL hash reproduces the body after a reload', async ({ page }) => {
  await openApp(page);
  await expect.poll(() => page.evaluate(() => location.hash)).toContain('z=');
  const meanHash = await page.evaluate(() => location.hash);
  await page.locator('#random-group').selectOption('all');
  await page.locator('#random').click();
  await idle(page);
  const skin = await page.evaluate(() => window.__tailorme!.skinVertices());
  await expect.poll(() => page.evaluate(() => location.hash)).not.toBe(meanHash);
  const url = page.url();
  await page.goto('about:blank');
  await openApp(page, url);
  expect(maxAbsDifference(await page.evaluate(() => window.__tailorme!.skinVertices()), skin)).toBeLessThan(1e-5);
});

test('a saved state file loads the same body back', async ({ page }) => {
  await openApp(page);
  await page.locator('#random-group').selectOption('all');
  await page.locator('#random').click();
  await idle(page);
  const sampled = await page.evaluate(() => window.__tailorme!.skinVertices());
  const [saved] = await Promise.all([page.waitForEvent('download'), page.locator('#save-state').click()]);
  const text = readFileSync((await saved.path())!, 'utf8');
  await page.locator('#reset').click();
  await idle(page);
  expect(maxAbsDifference(await page.evaluate(() => window.__tailorme!.skinVertices()), sampled)).toBeGreaterThan(0.001);
  await page.locator('#load-state').setInputFiles({ name: 'state.json', mimeType: 'application/json', buffer: Buffer.from(text) });
  await expect.poll(async () => {
    await idle(page);
    return maxAbsDifference(await page.evaluate(() => window.__tailorme!.skinVertices()), sampled);
  }).toBeLessThan(1e-4);
});

test('a slider drag is one undo step', async ({ page }) => {
  await openApp(page);
  const typed = page.locator('[data-latent=leg_length] input[type=number]');
  const start = await typed.inputValue();
  const box = (await page.locator('[data-latent=leg_length] input[type=range]').boundingBox())!;
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) await page.mouse.move(box.x + box.width / 2 + i * 8, box.y + box.height / 2);
  await page.mouse.up();
  await idle(page);
  expect(Number(await typed.inputValue())).toBeGreaterThan(Number(start));
  await page.locator('#undo').click();
  await idle(page);
  await expect(typed).toHaveValue(start);
  await expect(page.locator('#undo')).toBeDisabled();
});

test('once a soft-tissue edit settles, the skin is pushed out over the skeleton and the bones lie inside it; switched off, the decoded skin comes back', async ({ page }) => {
  // A seeded 1σ soft-tissue body whose decoded skin lies inside its skeleton wrap at the arms.
  const info: ModelInfo = JSON.parse(readFileSync('public/models/female/model.json', 'utf8'));
  const code = sampleCode(info.latents, info.mean_code, 1, 'soft', seededUniform(703), codeSampler(info.latents, info.code_correlation));
  const topology: TopologyJson = JSON.parse(readFileSync('public/models/female/topology.json', 'utf8'));
  const faces = new Uint32Array(decodeInt32(topology.faces_i32_base64));
  const bonesOutside = async () => {
    const skin = Float32Array.from(await page.evaluate(() => window.__tailorme!.skinVertices()));
    const bones = Float32Array.from(await page.evaluate(() => window.__tailorme!.boneVertices()));
    return pointsOutside(solidContainment(skin, faces), bones).length;
  };
  await openApp(page, `/${encodeStateHash({ sex: 'female', code, densityKgPerM3: 1010 })}`);
  const step = await page.evaluate(() => window.__tailorme!.lastCollisionStep());
  const settledSkin = await page.evaluate(() => window.__tailorme!.skinVertices());
  const wrap = await page.evaluate(() => window.__tailorme!.skeletonWrapVertices());
  const settledOutside = await bonesOutside();
  await expect(page.locator('#collision-status')).toContainText(`skin moved at ${step!.skinVerticesMoved.toLocaleString('en')} vertices`);
  await page.locator('#resolve-collisions').uncheck();
  await idle(page);
  expect(await page.evaluate(() => window.__tailorme!.lastCollisionStep())).toBeNull();
  await expect(page.locator('#collision-status')).toHaveText('');
  const decodedOutside = await bonesOutside();
  const moved = maxAbsDifference(settledSkin, await page.evaluate(() => window.__tailorme!.skinVertices()));
  console.log(`collision step: ${step?.skinVerticesMoved} skin vertices moved, at most ${step?.skinMaxMoveMm.toFixed(1)} mm, `
    + `${step?.ms.toFixed(0)} ms (${step?.backend}); bone vertices outside the skin ${settledOutside}, without it ${decodedOutside}`);
  expect(step).not.toBeNull();
  expect(step!.backend).toBe('wasm');
  expect(step!.wrapOutside).toBe(0);
  // The body must pierce for the step to show: 260 wrap vertices are out with the committed
  // female model.
  expect(decodedOutside).toBeGreaterThan(100);
  expect(settledOutside).toBeLessThan(decodedOutside / 20);
  expect(moved).toBeGreaterThan(0.002);
  // The skeleton is what the step keeps.
  expect(maxAbsDifference(wrap, await page.evaluate(() => window.__tailorme!.skeletonWrapVertices()))).toBe(0);
});

test('the wrap decoder\'s worker takes over the wrap part, and a code decodes to the same body before and after', async ({ page }) => {
  await openApp(page);
  const result = await page.evaluate(async () => {
    const hook = window.__tailorme!;
    const mean = hook.meanCode();
    const body = mean.slice();
    body[0] += 0.5; // a code other than the one shown (the store ignores an edit to the same state)
    await hook.timeDecode(body, 'readouts');
    const first = { split: hook.lastDecodeTimings()!.wrapInWorker, skin: hook.skinVertices(), wrap: hook.wrapVertices() };
    // Decode other bodies until the wrap worker is in use (it starts after the first session).
    let split = first.split;
    for (let i = 1; i <= 100 && !split; i++) {
      const code = mean.slice();
      code[0] -= 0.01 * i;
      await hook.timeDecode(code, 'readouts');
      split = hook.lastDecodeTimings()!.wrapInWorker;
      if (!split) await new Promise((resolve) => setTimeout(resolve, 50));
    }
    const other = mean.slice();
    other[0] += 1;
    await hook.timeDecode(other, 'readouts');
    await hook.timeDecode(body, 'readouts');
    const again = { split: hook.lastDecodeTimings()!.wrapInWorker, skin: hook.skinVertices(), wrap: hook.wrapVertices() };
    let maxDifference = 0;
    for (const layer of ['skin', 'wrap'] as const) {
      for (let i = 0; i < first[layer].length; i++) maxDifference = Math.max(maxDifference, Math.abs(first[layer][i] - again[layer][i]));
    }
    return { firstSplit: first.split, againSplit: again.split, maxDifference, rows: first.wrap.length / 3 };
  });
  // (vitest checks the parts against the whole graph to the bit: tests/unit/decoder-parts.test.ts)
  console.log(`first decode by parts: ${result.firstSplit}; later: ${result.againSplit}; largest difference ${result.maxDifference} m`);
  expect(result.againSplit).toBe(true);
  expect(result.rows).toBe(13348);
  // The first body may be decoded whole (the wrap worker not ready yet) or by parts: the same either way.
  expect(result.maxDifference).toBeLessThanOrEqual(1e-6);
});
