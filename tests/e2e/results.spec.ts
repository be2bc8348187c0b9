/** The study results view and the life-size calibration in the real page: the calibration by
 * keyboard gives the px/cm of the rectangle it shows, the body takes the scale that fits, and a
 * session handed to the test hook shows its PSE/JND tables and a plot per condition. */
import type { Page } from '@playwright/test';
import { expect, openApp, test } from './guard';
import type { StudySession, TrialRecord } from '../../src/study/trialLog';

const NOMINAL_PX_PER_CM = 96 / 2.54;
const CARD_CM = 8.56;

type Calibrating = Window & { calibration?: Promise<number | null> };

const T0 = Date.UTC(2026, 0, 5, 9, 0, 0);
const base = { outcome: 'responded' as const, responseTimeMs: 900, startedAtMs: T0, endedAtMs: T0 + 900, viewChanges: 0 };

/** Answers "heavier" `heavier` of `n` times at each level. */
function singleBlock(blockIndex: number, identity: 'own' | 'other', view: 'front' | 'side', counts: [number, number, number][]): TrialRecord[] {
  const trials: TrialRecord[] = [];
  for (const [stimulusPct, n, heavier] of counts) {
    for (let i = 0; i < n; i++) {
      trials.push({
        ...base, blockKind: 'forced-choice', blockIndex, trialIndex: trials.length, identity, view,
        display: 'single', stimulusPct, choice: i < heavier ? 'heavier' : 'thinner', alteredSide: null,
      });
    }
  }
  return trials;
}

/** The altered body on alternate sides; she picks the thinner one `thinner` of `n` times. */
function pairBlock(blockIndex: number, counts: [number, number, number][]): TrialRecord[] {
  const trials: TrialRecord[] = [];
  for (const [stimulusPct, n, thinner] of counts) {
    for (let i = 0; i < n; i++) {
      const alteredSide = i % 2 === 0 ? 'left' : 'right';
      const trueSide = alteredSide === 'left' ? 'right' : 'left';
      const thinnerSide = stimulusPct > 0 ? trueSide : alteredSide;
      trials.push({
        ...base, blockKind: 'forced-choice', blockIndex, trialIndex: trials.length, identity: 'own', view: 'front',
        display: 'pair', stimulusPct, alteredSide, choice: i < thinner ? thinnerSide : (thinnerSide === 'left' ? 'right' : 'left'),
      });
    }
  }
  return trials;
}

function adjustment(trialIndex: number, start: number, final: number): TrialRecord {
  return {
    ...base, blockKind: 'adjustment', blockIndex: 3, trialIndex, identity: 'own', view: 'turntable',
    responseTimeMs: 12000, endedAtMs: T0 + 12000, startOffsetPct: start, finalPct: final,
    trajectory: [{ tMs: 0, valuePct: start }, { tMs: 3000, valuePct: (start + final) / 2 }, { tMs: 7000, valuePct: final + 3 }, { tMs: 12000, valuePct: final }],
  };
}

const session: StudySession = {
  sessionId: 'results-e2e', participantCode: 'P-042', protocolId: 'mixed', protocolSha256: 'a'.repeat(64),
  appVersion: '0.1.0', bundleSha256: 'b'.repeat(64), startedAtMs: T0, endedAtMs: T0 + 900000,
  participantBmi: 22, displayPxPerCm: 40.72,
  trials: [
    // Φ((x − 3) / 6) × 10, rounded: symmetric about +3 % BMI.
    ...singleBlock(0, 'own', 'front', [[-20, 10, 0], [-12, 10, 0], [-6, 10, 1], [0, 10, 3], [6, 10, 7], [12, 10, 9], [20, 10, 10]]),
    ...pairBlock(1, [[-16, 10, 0], [-8, 10, 2], [8, 10, 6], [16, 10, 8], [24, 10, 10]]),
    // Every answer "heavier": no function can be fitted.
    ...singleBlock(2, 'other', 'side', [[-10, 6, 6], [10, 6, 6]]),
    adjustment(0, -15, 4), adjustment(1, 12, -2), adjustment(2, -8, 10),
  ],
};

const en = (value: number, digits = 1): string => new Intl.NumberFormat('en', { maximumFractionDigits: digits }).format(value);
const signed = (value: number): string => (en(Math.abs(value)) === '0' ? '0' : `${value > 0 ? '+' : '−'}${en(Math.abs(value))}`);

test('the calibration dialog by keyboard gives the px/cm of the rectangle it shows', async ({ page }) => {
  await page.goto('/');
  await page.waitForFunction(() => window.__tailorme !== undefined);
  await page.evaluate(() => { (window as Calibrating).calibration = window.__tailorme!.results.calibrate(); });
  const dialog = page.getByRole('dialog', { name: 'Life-size calibration' });
  await expect(dialog).toBeVisible();
  const outline = dialog.getByRole('slider', { name: 'Size of the outline' });
  await expect(outline).toBeFocused();
  const start = await outline.boundingBox();
  expect(start!.width).toBeCloseTo(NOMINAL_PX_PER_CM * CARD_CM, 1);
  expect(start!.height).toBeCloseTo(NOMINAL_PX_PER_CM * 5.398, 1);

  // +30 px, then −5 px: the card's 85.60 mm now span 25 px more than CSS's nominal centimetres.
  for (let i = 0; i < 3; i++) await page.keyboard.press('Shift+ArrowRight');
  for (let i = 0; i < 5; i++) await page.keyboard.press('ArrowLeft');
  const width = NOMINAL_PX_PER_CM * CARD_CM + 25;
  const expected = width / CARD_CM;
  const box = await outline.boundingBox();
  expect(box!.width).toBeCloseTo(width, 1);
  expect(box!.height).toBeCloseTo(width * (5.398 / 8.56), 1);
  await expect(outline).toHaveAttribute('aria-valuetext', `${en(width)} px long: ${en(expected, 2)} px/cm`);
  await expect(dialog.locator('.calibration-result')).toHaveText(`Result: ${en(expected, 2)} CSS px per cm`);
  await page.screenshot({ path: 'test-results/screenshots/calibration-card.png' });
  await page.keyboard.press('Enter');
  await expect(dialog).toBeHidden();
  expect(await page.evaluate(() => (window as Calibrating).calibration)).toBeCloseTo(expected, 9);

  // The ruler: from 40 px/cm, the bar is 400 px for its 10 cm; four presses make 40.4 px/cm.
  await page.evaluate(() => { (window as Calibrating).calibration = window.__tailorme!.results.calibrate(40); });
  await expect(outline).toBeFocused();
  await page.keyboard.press('Shift+Tab');
  await expect(dialog.getByRole('radio', { name: /Bank card/ })).toBeFocused();
  await page.keyboard.press('ArrowDown');
  await expect(dialog.getByRole('radio', { name: /Ruler/ })).toBeChecked();
  await page.keyboard.press('Tab');
  await expect(outline).toBeFocused();
  expect((await outline.boundingBox())!.width).toBeCloseTo(400, 1);
  for (let i = 0; i < 4; i++) await page.keyboard.press('ArrowUp');
  expect((await outline.boundingBox())!.width).toBeCloseTo(404, 1);
  await expect(dialog.locator('.calibration-result')).toHaveText('Result: 40.4 CSS px per cm');
  // Escape cancels: nothing is taken.
  await page.keyboard.press('Escape');
  await expect(dialog).toBeHidden();
  expect(await page.evaluate(() => (window as Calibrating).calibration)).toBeNull();

  // By pointer: the handle dragged 50 px to the right makes the card 50 px longer.
  await page.evaluate(() => { (window as Calibrating).calibration = window.__tailorme!.results.calibrate(); });
  const handle = dialog.locator('.calibration-handle');
  const grip = (await handle.boundingBox())!;
  await page.mouse.move(grip.x + grip.width / 2, grip.y + grip.height / 2);
  await page.mouse.down();
  await page.mouse.move(grip.x + grip.width / 2 + 25, grip.y + grip.height / 2 + 5, { steps: 3 });
  await page.mouse.move(grip.x + grip.width / 2 + 50, grip.y + grip.height / 2 + 10, { steps: 3 });
  await page.mouse.up();
  expect((await outline.boundingBox())!.width).toBeCloseTo(NOMINAL_PX_PER_CM * CARD_CM + 50, 1);
  await dialog.getByRole('button', { name: 'Use this size' }).click();
  expect(await page.evaluate(() => (window as Calibrating).calibration)).toBeCloseTo(NOMINAL_PX_PER_CM + 50 / CARD_CM, 9);
});

/** The height in CSS px of what the view draws: the rows of a screenshot of #viewport that
 * differ from its background, measured in the page on a 2D canvas. */
async function drawnBodyHeightPx(page: Page): Promise<number> {
  await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
  // The toolbar floats over the view; only the drawing is measured.
  const png = await page.locator('#viewport').screenshot({ style: '.view-toolbar, #loading, #notice { visibility: hidden !important; }' });
  return page.evaluate(async (dataUrl) => {
    const image = new Image();
    image.src = dataUrl;
    await image.decode();
    const canvas = document.createElement('canvas');
    canvas.width = image.width;
    canvas.height = image.height;
    const context = canvas.getContext('2d')!;
    context.drawImage(image, 0, 0);
    const { data, width, height } = context.getImageData(0, 0, image.width, image.height);
    // The view's edges carry the layout's borders: the background is read, and the body looked
    // for, inside them.
    const edge = 4;
    const corner = 4 * (edge * width + edge);
    const background = [data[corner], data[corner + 1], data[corner + 2]];
    let top = -1;
    let bottom = -1;
    for (let y = edge; y < height - edge; y++) {
      for (let x = edge; x < width - edge; x++) {
        const i = 4 * (y * width + x);
        if (Math.abs(data[i] - background[0]) + Math.abs(data[i + 1] - background[1]) + Math.abs(data[i + 2] - background[2]) > 24) {
          if (top < 0) top = y;
          bottom = y;
          break;
        }
      }
    }
    return top < 0 ? 0 : (bottom - top + 1) / window.devicePixelRatio;
  }, `data:image/png;base64,${png.toString('base64')}`);
}

test('the body is shown at life size where it fits, and says the scale it had to use where not', async ({ page }) => {
  await openApp(page);
  const heightCm = (await page.evaluate(() => window.__tailorme!.readouts()))!.heightCm;
  const viewportPx = await page.locator('#viewport').evaluate((element) => element.clientHeight);
  // 96 dpi: the body would need heightCm × 37.8 px, far more than the viewport has.
  const desk = await page.evaluate((pxPerCm) => window.__tailorme!.results.showLifeSize(pxPerCm), NOMINAL_PX_PER_CM);
  const scale = (viewportPx / 1.28) / (heightCm * NOMINAL_PX_PER_CM);
  expect(desk.scale).toBeCloseTo(scale, 6);
  expect(desk.message).toBe(`Shown at ${Math.floor(scale * 100)} % of life size: the screen is too small for the whole body at true size.`);
  // A screen with 2 px per cm (a wall display seen from afar) holds the body at life size.
  const wall = await page.evaluate(() => window.__tailorme!.results.showLifeSize(2));
  expect(wall.scale).toBe(1);
  expect(wall.bodyHeightPx).toBeCloseTo(heightCm * 2, 6);
  expect(wall.message).toBe('Shown at life size (2 px/cm).');
  expect(wall.distanceM).toBeGreaterThan(desk.distanceM);
  // On screen the body is 2 px per cm tall, give or take the toes, which stand nearer the camera
  // than the plane it is scaled on.
  const wallPx = await drawnBodyHeightPx(page);
  expect(Math.abs(wallPx / (heightCm * 2) - 1)).toBeLessThan(0.02);
  await page.evaluate((pxPerCm) => window.__tailorme!.results.showLifeSize(pxPerCm), NOMINAL_PX_PER_CM);
  const deskPx = await drawnBodyHeightPx(page);
  expect(Math.abs(deskPx / desk.bodyHeightPx - 1)).toBeLessThan(0.02);
});

test('the results view shows the PSE/JND table and an SVG per forced-choice condition, and the trajectories', async ({ page }) => {
  await page.goto('/');
  await page.waitForFunction(() => window.__tailorme !== undefined);
  const summary = await page.evaluate((s) => window.__tailorme!.results.show(s), session);
  const view = page.locator('.study-results');
  await expect(view.getByRole('heading', { name: 'Study results' })).toBeVisible();
  await expect(view.locator('[data-fact=participant-bmi]')).toHaveText('22 kg/m²');
  await expect(view.locator('[data-fact=screen]')).toHaveText('40.72 px/cm');

  const forcedChoice = view.locator('.results-condition[data-kind="forced-choice"]');
  await expect(forcedChoice).toHaveCount(3);
  for (let i = 0; i < 3; i++) {
    const plot = forcedChoice.nth(i).locator('svg[role="img"]');
    await expect(plot).toHaveCount(1);
    expect((await plot.getAttribute('aria-label'))!.length).toBeGreaterThan(20);
  }

  // The single display of her own body, fitted: PSE about +3 % BMI, table and plot agree.
  const fitted = summary.conditions[0];
  if (fitted.kind !== 'forced-choice' || !fitted.fit.ok || !fitted.fit.ci) throw new Error('the first condition should be a fitted forced choice');
  expect(fitted.fit.pse).toBeGreaterThan(1.5);
  expect(fitted.fit.pse).toBeLessThan(4.5);
  const { pse, jnd, lapse, ci } = fitted.fit;
  const own = forcedChoice.nth(0);
  await expect(own.getByRole('heading')).toHaveText('Forced choice · own body · front view · one body');
  await expect(own.locator('[data-row=pse] td')).toHaveText(
    `${signed(pse)} % BMI (95 % CI ${signed(ci.pse[0])} % BMI to ${signed(ci.pse[1])} % BMI)`);
  await expect(own.locator('[data-row=jnd] td')).toHaveText(`${en(jnd)} % BMI (95 % CI ${en(ci.jnd[0])} % BMI to ${en(ci.jnd[1])} % BMI)`);
  await expect(own.locator('[data-row=lapse] td')).toHaveText(`${en(lapse * 100)} %`);
  await expect(own.locator('[data-row=trials] td')).toHaveText('70 of 70');
  await expect(own.locator('svg')).toHaveAttribute('aria-label',
    `Psychometric function: PSE ${signed(pse)} % BMI (95 % CI ${signed(ci.pse[0])} to ${signed(ci.pse[1])} % BMI), JND ${en(jnd)} % BMI; 70 trials at 7 levels.`);
  await expect(own.locator('circle.response-level')).toHaveCount(7);
  await expect(own.locator('path.psychometric-curve')).toHaveCount(1);
  await expect(own.locator('line.pse-ci')).toHaveCount(1);

  // The pair display is read at the midpoints of its two bodies.
  const pair = forcedChoice.nth(1);
  await expect(pair.getByRole('heading')).toHaveText('Forced choice · own body · front view · two bodies side by side');
  await expect(pair.locator('svg text', { hasText: 'Midpoint of the two bodies (% BMI)' })).toHaveCount(1);
  await expect(pair.locator('svg text', { hasText: 'Chose the thinner body (%)' })).toHaveCount(1);
  await expect(pair.locator('[data-row=pse] td')).toContainText('% BMI');

  // All answers alike: the reason in words, and a plot of the answers alone.
  const failed = forcedChoice.nth(2);
  await expect(failed.locator('[data-row=fit] td')).toHaveText('not fitted: every answer was the same, so the PSE lies outside the tested range');
  await expect(failed.locator('[data-row=pse]')).toHaveCount(0);
  await expect(failed.locator('svg')).toHaveAttribute('aria-label', /^No function fitted \(12 trials, stimulus levels: 2\): every answer was the same/);
  await expect(failed.locator('path.psychometric-curve')).toHaveCount(0);

  // Adjustment: final 4, −2 and 10 % BMI: mean +4, SD 6; BPI 104 %; BMI 22 × 1.04 = 22.88 kg/m².
  const adjusted = view.locator('.results-condition[data-kind="adjustment"]');
  await expect(adjusted).toHaveCount(1);
  await expect(adjusted.locator('[data-row=chosen] td')).toHaveText('+4 % BMI ± 6 % BMI');
  await expect(adjusted.locator('[data-row=bpi] td')).toHaveText('104 % ± 6 %');
  await expect(adjusted.locator('[data-row=perceived-bmi] td')).toHaveText('22.9 kg/m² ± 1.3 kg/m²');
  await expect(adjusted.locator('path.trajectory')).toHaveCount(3);
  await expect(adjusted.locator('svg[role="img"]')).toHaveAttribute('aria-label', '3 dial trajectories over up to 12 s; final values from −2 to +10 % BMI.');
  await own.screenshot({ path: 'test-results/screenshots/study-results-forced-choice.png' });
  await pair.screenshot({ path: 'test-results/screenshots/study-results-pair.png' });
  await adjusted.screenshot({ path: 'test-results/screenshots/study-results-adjustment.png' });
});
