import { readFileSync } from 'node:fs';
import AxeBuilder from '@axe-core/playwright';
import type { Page } from '@playwright/test';
import { expect, openApp, test } from './guard';
import { parseProtocol, type Protocol } from '../../src/study/protocol';
import { constantStimulusTrials } from '../../src/study/staircase';
import { TRIAL_CSV_COLUMNS } from '../../src/study/trialLog';

const FIXTURE = 'tests/e2e/fixtures/short-protocol.json';
const GUARD = 'kiosk-7';

function fixtureProtocol(): Protocol {
  const result = parseProtocol(readFileSync(FIXTURE, 'utf8'));
  if (!result.ok) throw new Error(JSON.stringify(result.errors));
  return result.protocol;
}

/** What the participant answered, in trial order, to check the CSV against. */
interface Answer {
  kind: 'adjustment' | 'single' | 'pair';
  choice: string;
}

/** The visible text of the page holds no digit while the participant view is up. */
async function expectNoDigits(page: Page): Promise<void> {
  const text = await page.locator('body').innerText();
  expect(text, 'the participant view shows no number').not.toMatch(/\d/);
}

async function setUpSession(page: Page): Promise<readonly number[]> {
  await openApp(page);
  const ownCode = (await page.evaluate(() => window.__tailorme!.state())).code;
  await page.locator('#study-open').click();
  await expect(page.locator('#study-dialog')).toBeVisible();
  // A code that is only spaces, and a name with spaces, are refused with a reason.
  await page.locator('#study-participant-code').fill('   ');
  await page.locator('#study-start').click();
  await expect(page.locator('.study-field-error').first()).toContainText('participant code');
  await page.locator('#study-participant-code').fill('Anna Meier');
  await page.locator('#study-start').click();
  await expect(page.locator('#study-participant-code-error')).toContainText('without spaces');
  // A protocol with mistakes lists each by its field.
  await page.locator('#study-protocol-file').setInputFiles({ name: 'broken.json', mimeType: 'application/json',
    buffer: Buffer.from(JSON.stringify({ ...JSON.parse(readFileSync(FIXTURE, 'utf8')), blocks: [{ kind: 'adjustment', identity: 'self' }] })) });
  await expect(page.locator('#study-protocol-status')).toContainText('blocks[0].identity');
  await page.locator('#study-participant-code').fill('P-017');
  await page.locator('#study-protocol-file').setInputFiles(FIXTURE);
  await expect(page.locator('#study-protocol-status')).toContainText('8 trials planned');
  await page.locator('#study-guard-code').fill(GUARD);
  return ownCode;
}

/** The trial on screen once its controls are up. */
async function nextTask(page: Page): Promise<'adjustment' | 'single' | 'pair' | 'break' | 'finished'> {
  const ready = page.locator('.study-confirm').or(page.locator('.study-answer-heavier')).or(page.locator('.study-body-choice'))
    .or(page.locator('.study-continue')).or(page.locator('.study-prompt.finished'));
  await expect(ready.first()).toBeVisible({ timeout: 60_000 });
  if (await page.locator('.study-confirm').isVisible()) return 'adjustment';
  if (await page.locator('.study-answer-heavier').isVisible()) return 'single';
  if (await page.locator('.study-body-choice').first().isVisible()) return 'pair';
  if (await page.locator('.study-continue').isVisible()) return 'break';
  return 'finished';
}

async function center(page: Page, selector: string, xShare = 0.5): Promise<{ x: number; y: number }> {
  // A touch user scrolls the dialog to what she taps.
  await page.locator(selector).first().scrollIntoViewIfNeeded();
  const box = await page.locator(selector).first().boundingBox();
  if (!box) throw new Error(`${selector} is not on screen`);
  expect(box.height, `${selector} is a big touch target`).toBeGreaterThanOrEqual(44);
  return { x: box.x + box.width * xShare, y: box.y + box.height / 2 };
}

async function tap(page: Page, selector: string, xShare = 0.5): Promise<void> {
  const { x, y } = await center(page, selector, xShare);
  await page.touchscreen.tap(x, y);
}

/** Runs the participant's part; `input` says how she answers. Returns her answers. */
async function runParticipant(page: Page, input: 'touch' | 'keyboard'): Promise<Answer[]> {
  const answers: Answer[] = [];
  let single = 0;
  let pair = 0;
  const shots = new Set<string>();
  for (;;) {
    const task = await nextTask(page);
    await expectNoDigits(page);
    await expect(page.locator('.topbar')).toBeHidden();
    await expect(page.locator('aside.panel')).toBeHidden();
    await expect(page.locator('.view-toolbar')).toBeHidden();
    if (!shots.has(task)) {
      shots.add(task);
      await page.screenshot({ path: `test-results/screenshots/study-${input}-${task}.png` });
    }
    if (task === 'finished') break;
    if (task === 'break') {
      if (input === 'touch') await tap(page, '.study-continue');
      else {
        await expect(page.locator('.study-continue')).toBeFocused();
        await page.keyboard.press('Enter');
      }
      continue;
    }
    if (task === 'adjustment') {
      // The turntable turns, counted as view changes; then the dial is moved and confirmed.
      if (input === 'touch') {
        await tap(page, '.study-turn-right');
        await tap(page, '#study-dial', answers.length === 0 ? 0.4 : 0.6);
        await tap(page, '.study-confirm');
      } else {
        await expect(page.locator('#study-dial')).toBeFocused();
        for (let i = 0; i < 3; i++) await page.keyboard.press('ArrowRight');
        await page.keyboard.press('PageDown');
        await page.keyboard.press('Tab');
        await expect(page.locator('.study-confirm')).toBeFocused();
        await page.keyboard.press('Tab');
        await expect(page.locator('.study-turn-left')).toBeFocused();
        await page.keyboard.press('Enter');
        await page.keyboard.press('ArrowRight');
        await page.keyboard.press('Shift+Tab');
        await expect(page.locator('.study-confirm')).toBeFocused();
        await page.keyboard.press('Enter');
      }
      answers.push({ kind: 'adjustment', choice: '' });
      await expect(page.locator('.study-confirm')).toBeHidden();
      continue;
    }
    if (task === 'single') {
      const choice = single++ % 2 === 0 ? 'heavier' : 'thinner';
      if (input === 'touch') await tap(page, `.study-answer-${choice}`);
      else {
        await expect(page.locator('.study-answer-thinner')).toBeFocused();
        if (choice === 'heavier') await page.keyboard.press('Tab');
        await page.keyboard.press('Enter');
      }
      answers.push({ kind: 'single', choice });
      await expect(page.locator(`.study-answer-${choice}`)).toBeHidden();
      continue;
    }
    const side = pair++ % 2 === 0 ? 'right' : 'left';
    await expect(page.locator('.study-body-choice img')).toHaveCount(2);
    if (input === 'touch') await tap(page, `.study-body-choice[data-side=${side}]`);
    else {
      await expect(page.locator('.study-body-choice[data-side=left]')).toBeFocused();
      if (side === 'right') await page.keyboard.press('Tab');
      await page.keyboard.press('Enter');
    }
    answers.push({ kind: 'pair', choice: side });
    await expect(page.locator('.study-body-choice')).toHaveCount(0);
  }
  return answers;
}

/** Back to the clinician: a wrong guard code keeps the participant view. */
async function leaveWithGuard(page: Page, input: 'touch' | 'keyboard'): Promise<void> {
  if (input === 'touch') await tap(page, '.study-leave');
  else {
    await expect(page.locator('.study-leave')).toBeFocused();
    await page.keyboard.press('Enter');
  }
  await expect(page.locator('#study-guard-input')).toBeFocused();
  await page.keyboard.type('wrong');
  await page.keyboard.press('Enter');
  await expect(page.locator('.study-guard-message')).toContainText('not right');
  await expectNoDigits(page);
  await page.keyboard.press('Escape');
  await expect(page.locator('.study-participant-view')).toBeVisible();
  await expect(page.locator('#study-dialog')).toBeHidden();
  await page.locator('#study-guard-input').fill(GUARD);
  if (input === 'touch') await tap(page, '.study-guard-submit');
  else await page.keyboard.press('Enter');
  await expect(page.locator('#study-results')).toBeVisible();
  await expect(page.locator('.study-participant-view')).toHaveCount(0);
}

async function checkCsv(page: Page, answers: Answer[]): Promise<void> {
  const [download] = await Promise.all([page.waitForEvent('download'), page.locator('#study-download-csv').click()]);
  expect(download.suggestedFilename()).toMatch(/^P-017_e2e-short_.*\.csv$/);
  const text = readFileSync((await download.path())!, 'utf8');
  const [header, ...rows] = text.trimEnd().split('\r\n');
  expect(header.split(',')).toEqual([...TRIAL_CSV_COLUMNS]);
  const cells = rows.map((row) => Object.fromEntries(row.split(',').map((cell, i) => [TRIAL_CSV_COLUMNS[i], cell])));
  expect(cells).toHaveLength(answers.length);
  expect(cells).toHaveLength(8);
  const protocol = fixtureProtocol();
  const stimuli = (blockIndex: number): number[] => {
    const block = protocol.blocks[blockIndex];
    if (block.kind !== 'forced-choice' || block.stimuli.method !== 'constant') throw new Error('fixture block');
    return constantStimulusTrials(block.stimuli.levelsPct, block.stimuli.repetitions, block.stimuli.seed);
  };
  const expected: { block: number; trial: number; kind: string; display: string; stimulus?: number }[] = [
    ...[0, 1].map((trial) => ({ block: 0, trial, kind: 'adjustment', display: '' })),
    ...stimuli(1).map((stimulus, trial) => ({ block: 1, trial, kind: 'forced-choice', display: 'single', stimulus })),
    ...stimuli(2).map((stimulus, trial) => ({ block: 2, trial, kind: 'forced-choice', display: 'pair', stimulus })),
  ];
  cells.forEach((row, i) => {
    const want = expected[i];
    expect(row.participant_code).toBe('P-017');
    expect(row.protocol_id).toBe('e2e-short');
    expect(row.protocol_sha256).toMatch(/^[0-9a-f]{64}$/);
    expect(row.bundle_sha256).toMatch(/^[0-9a-f]{64}$/);
    expect(row.app_version).toMatch(/^\d+\.\d+\.\d+/);
    expect(Number(row.block_index)).toBe(want.block);
    expect(Number(row.trial_index)).toBe(want.trial);
    expect(row.block_kind).toBe(want.kind);
    expect(row.display).toBe(want.display);
    expect(row.outcome).toBe('responded');
    expect(Number(row.response_time_ms)).toBeGreaterThan(0);
    expect(Date.parse(row.ended_at)).toBeGreaterThanOrEqual(Date.parse(row.started_at));
    if (want.kind === 'adjustment') {
      const start = Number(row.stimulus_pct);
      expect(Math.abs(start)).toBeGreaterThanOrEqual(10);
      expect(Math.abs(start)).toBeLessThanOrEqual(20);
      expect(row.response_pct).not.toBe('');
      expect(Number(row.response_pct)).not.toBe(start);
      expect(row.trajectory.split(';').length).toBeGreaterThanOrEqual(2);
      expect(row.trajectory.startsWith(`0:${start.toFixed(3).replace(/\.?0+$/, '')}`)).toBe(true);
      expect(Number(row.view_changes)).toBeGreaterThanOrEqual(1);
      expect(row.identity).toBe('own');
      expect(row.view).toBe('turntable');
    } else {
      expect(Number(row.stimulus_pct)).toBe(want.stimulus);
      expect(row.choice).toBe(answers[i].choice);
      expect(row.trajectory).toBe('');
      if (want.display === 'pair') expect(['left', 'right']).toContain(row.altered_side);
      else expect(row.altered_side).toBe('');
    }
  });
}

async function checkRestored(page: Page, ownCode: readonly number[]): Promise<void> {
  await page.evaluate(() => window.__tailorme!.whenIdle());
  const code = (await page.evaluate(() => window.__tailorme!.state())).code;
  expect(code).toEqual(ownCode);
  await expect(page.locator('.topbar')).toBeVisible();
}

test.describe('a whole study session by touch', () => {
  test.use({ hasTouch: true });
  test('set-up, eight trials tapped, the guard code, the CSV row by row, the own body back', async ({ page }) => {
    test.setTimeout(300_000);
    const ownCode = await setUpSession(page);
    await tap(page, '#study-start');
    const answers = await runParticipant(page, 'touch');
    expect(answers.map((a) => a.kind)).toEqual(['adjustment', 'adjustment', 'single', 'single', 'single', 'single', 'pair', 'pair']);
    await leaveWithGuard(page, 'touch');
    await expect(page.locator('#study-results-line')).toContainText('Complete: 8 trials, 0 of them timed out');
    await checkCsv(page, answers);
    await checkRestored(page, ownCode);
  });
});

test('a whole study session with the keyboard alone', async ({ page }) => {
  test.setTimeout(300_000);
  const ownCode = await setUpSession(page);
  await page.locator('#study-guard-code').focus();
  // From the last field to Start by Tab alone.
  for (let i = 0; i < 10 && !(await page.locator('#study-start').evaluate((el) => el === document.activeElement)); i++) {
    await page.keyboard.press('Tab');
  }
  await expect(page.locator('#study-start')).toBeFocused();
  await page.keyboard.press('Enter');
  const answers = await runParticipant(page, 'keyboard');
  expect(answers).toHaveLength(8);
  await leaveWithGuard(page, 'keyboard');
  await expect(page.locator('#study-summary .results-condition')).toHaveCount(3);
  await page.screenshot({ path: 'test-results/screenshots/study-results.png' });
  await checkCsv(page, answers);
  const [json] = await Promise.all([page.waitForEvent('download'), page.locator('#study-download-json').click()]);
  const session = JSON.parse(readFileSync((await json.path())!, 'utf8')) as { format: string; trials: unknown[]; bundleHash: string;
    screenCalibration: { pxPerCm: number | null } };
  expect(session.format).toBe('tailorme-session/1');
  expect(session.trials).toHaveLength(8);
  expect(session.screenCalibration).toEqual({ pxPerCm: null });
  await checkRestored(page, ownCode);
});

test('another identity of matched stature and BMI, a staircase driven by the answers, a trial timed out', async ({ page }) => {
  test.setTimeout(240_000);
  await openApp(page);
  const ownCode = (await page.evaluate(() => window.__tailorme!.state())).code;
  const own = (await page.evaluate(() => window.__tailorme!.readouts()))!;
  await page.locator('#study-open').click();
  await page.locator('#study-participant-code').fill('P-018');
  await page.locator('#study-protocol-file').setInputFiles('tests/e2e/fixtures/other-identity-protocol.json');
  await expect(page.locator('#study-protocol-status')).toContainText('3 trials planned');
  await page.locator('#study-guard-code').fill(GUARD);
  await page.locator('#study-start').click();
  // Trial 1: "heavier" (the staircase steps down); trial 2: no answer (timed out: the level is
  // shown again, and the staircase still needs three answers); trial 3: "thinner" (up); trial 4:
  // "heavier".
  await page.locator('.study-answer-heavier').click({ timeout: 90_000 });
  await expect(page.locator('.study-participant-view')).toHaveAttribute('data-trial', '0:1', { timeout: 60_000 });
  const otherState = (await page.evaluate(() => window.__tailorme!.state())).code;
  expect(otherState).not.toEqual(ownCode);
  await expectNoDigits(page);
  await expect(page.locator('.study-participant-view')).toHaveAttribute('data-trial', '0:2', { timeout: 30_000 });
  await page.locator('.study-answer-thinner').click();
  await expect(page.locator('.study-participant-view')).toHaveAttribute('data-trial', '0:3', { timeout: 60_000 });
  await page.locator('.study-answer-heavier').click();
  await expect(page.locator('.study-prompt.finished')).toBeVisible({ timeout: 60_000 });
  await page.locator('.study-leave').click();
  await page.locator('#study-guard-input').fill(GUARD);
  await page.keyboard.press('Enter');
  await expect(page.locator('#study-results-line')).toContainText('4 trials, 1 of them timed out');
  const [download] = await Promise.all([page.waitForEvent('download'), page.locator('#study-download-csv').click()]);
  const rows = readFileSync((await download.path())!, 'utf8').trimEnd().split('\r\n').slice(1)
    .map((row) => Object.fromEntries(row.split(',').map((cell, i) => [TRIAL_CSV_COLUMNS[i], cell])));
  expect(rows.map((r) => r.identity)).toEqual(['other', 'other', 'other', 'other']);
  expect(rows.map((r) => r.outcome)).toEqual(['responded', 'timed-out', 'responded', 'responded']);
  expect(rows.map((r) => r.choice)).toEqual(['heavier', '', 'thinner', 'heavier']);
  expect(rows.map((r) => Number(r.stimulus_pct))).toEqual([12, 6, 6, 12]);
  expect(rows[1].response_time_ms).toBe('');
  expect(Date.parse(rows[1].ended_at) - Date.parse(rows[1].started_at)).toBeGreaterThanOrEqual(4000);
  const [json] = await Promise.all([page.waitForEvent('download'), page.locator('#study-download-json').click()]);
  const match = (JSON.parse(readFileSync((await json.path())!, 'utf8')) as { otherIdentity: {
    participantStatureCm: number; otherStatureCm: number; participantBmi: number; otherBmi: number; otherBmiDrawn: number; } }).otherIdentity;
  console.log(`other identity: stature ${match.otherStatureCm.toFixed(2)} cm for ${match.participantStatureCm.toFixed(2)} cm, `
    + `BMI ${match.otherBmi.toFixed(3)} (drawn ${match.otherBmiDrawn.toFixed(3)}) for ${match.participantBmi.toFixed(3)} kg/m²`);
  // The drawn body is another one: its BMI before the dial is not hers.
  expect(Math.abs(match.otherBmiDrawn - match.participantBmi)).toBeGreaterThan(0.01);
  expect(match.participantStatureCm).toBeCloseTo(own.heightCm, 6);
  expect(Math.abs(match.otherStatureCm - match.participantStatureCm)).toBeLessThan(5);
  expect(Math.abs(match.otherBmi / match.participantBmi - 1)).toBeLessThan(0.01);
  await checkRestored(page, ownCode);
});

test('a body from height and weight; a session broken off at once with the guard code keeps its record', async ({ page }) => {
  test.setTimeout(240_000);
  await openApp(page);
  await page.locator('#study-open').click();
  await page.locator('#study-participant-code').fill('P-019');
  await page.locator('#study-body-measures').check();
  await page.locator('#study-stature').fill('300');
  await page.locator('#study-weight').fill('64,5');
  await page.locator('#study-protocol').selectOption('constant-stimuli.json');
  await expect(page.locator('#study-protocol-status')).toContainText('126 trials planned');
  await page.locator('#study-guard-code').fill(GUARD);
  await page.locator('#study-start').click();
  await expect(page.locator('#study-stature-error')).toContainText('from 130 to 210');
  await page.locator('#study-stature').fill('162');
  await page.locator('#study-start').click();
  await expect(page.locator('.study-answer-heavier')).toBeVisible({ timeout: 120_000 });
  const setBody = (await page.evaluate(() => window.__tailorme!.readouts()))!;
  await page.locator('.study-leave').click();
  await page.locator('#study-guard-input').fill(GUARD);
  await page.locator('.study-guard-submit').click();
  await expect(page.locator('#study-results-line')).toContainText('Broken off after 0 trials');
  const restored = (await page.evaluate(() => window.__tailorme!.readouts()))!;
  console.log(`body set to ${restored.heightCm.toFixed(1)} cm, BMI ${restored.bmi.toFixed(2)} kg/m² (asked 162 cm, ${(64.5 / 1.62 ** 2).toFixed(2)})`);
  expect(Math.abs(restored.heightCm - 162)).toBeLessThanOrEqual(0.5);
  expect(Math.abs(restored.bmi / (64.5 / 1.62 ** 2) - 1)).toBeLessThanOrEqual(0.01);
  // The first trial showed a changed body; the session ended on the participant's own.
  expect(setBody.bmi).not.toBeCloseTo(restored.bmi, 2);
  const [json] = await Promise.all([page.waitForEvent('download'), page.locator('#study-download-json').click()]);
  const session = JSON.parse(readFileSync((await json.path())!, 'utf8')) as { endedAt: string | null; trials: unknown[]; participantBmi: number };
  expect(session.endedAt).toBeNull();
  expect(session.trials).toEqual([]);
  expect(session.participantBmi).toBeCloseTo(restored.bmi, 6);
});

test('the study mode follows the page\'s language: a German set-up, participant view and results', async ({ page }) => {
  test.setTimeout(180_000);
  await openApp(page);
  await page.locator('#language').selectOption('de');
  await expect(page.locator('#study-open')).toHaveText('Studie');
  await page.locator('#study-open').click();
  await expect(page.locator('#study-dialog-title')).toHaveText('Studiensitzung');
  await page.locator('#study-start').click();
  await expect(page.locator('#study-participant-code-error')).toHaveText('Geben Sie einen Teilnehmercode ein.');
  await page.locator('#study-participant-code').fill('P-020');
  await page.locator('#study-protocol-file').setInputFiles(FIXTURE);
  await expect(page.locator('#study-protocol-status')).toContainText('8 Durchgänge geplant');
  await page.locator('#study-guard-code').fill(GUARD);
  await page.locator('#study-start').click();
  await expect(page.locator('.study-confirm')).toHaveText('Bestätigen', { timeout: 60_000 });
  await expect(page.locator('.study-turn-left')).toHaveText('Nach links drehen');
  await expectNoDigits(page);
  await page.locator('.study-leave').click();
  await page.locator('#study-guard-input').fill('falsch');
  await page.keyboard.press('Enter');
  await expect(page.locator('.study-guard-message')).toHaveText('Dieser Code ist nicht richtig.');
  await page.locator('#study-guard-input').fill(GUARD);
  await page.keyboard.press('Enter');
  await expect(page.locator('#study-results-line')).toContainText('Abgebrochen nach 0 Durchgängen');
  // Shut, switched to English, opened again: the results are worded again.
  await page.keyboard.press('Escape');
  await page.locator('#language').selectOption('en');
  await page.locator('#study-open').click();
  await expect(page.locator('#study-results-line')).toContainText('Broken off after 0 trials');
  await expect(page.locator('#study-dialog-title')).toHaveText('Study session');
});

/** Serious and critical WCAG 2.1 A/AA findings of axe on the page as it is now. */
async function axeFindings(page: Page, part: string): Promise<string[]> {
  const { violations } = await new AxeBuilder({ page }).withTags(['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'best-practice'])
    .exclude('canvas').analyze();
  return violations.filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${part}: ${v.id} (${v.impact}) ${v.help}: ${v.nodes.slice(0, 3).map((n) => n.target.join(' ')).join(', ')}`);
}

test('axe finds no serious or critical violation in the set-up, the participant\'s tasks and the results', async ({ page }) => {
  test.setTimeout(240_000);
  await openApp(page);
  await page.locator('#study-open').click();
  await page.locator('#study-start').click();
  await page.locator('#study-body-measures').check();
  await page.locator('#study-protocol-file').setInputFiles({ name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from('{"schema": 1}') });
  await expect(page.locator('#study-protocol-status')).toContainText('schema');
  const found = await axeFindings(page, 'set-up with errors');
  await page.locator('#study-body-shown').check();
  await page.locator('#study-participant-code').fill('P-021');
  await page.locator('#study-protocol-file').setInputFiles(FIXTURE);
  await page.locator('#study-guard-code').fill(GUARD);
  await page.locator('#study-start').click();
  for (let i = 0; i < 8; i++) {
    const task = await nextTask(page);
    if (task === 'finished') break;
    if (i === 0 || task !== 'adjustment') found.push(...await axeFindings(page, `participant view, ${task}`));
    if (task === 'adjustment') await page.locator('.study-confirm').click();
    else if (task === 'single') await page.locator('.study-answer-thinner').click();
    else if (task === 'break') {
      await page.locator('.study-continue').click();
      i--;
    } else await page.locator('.study-body-choice[data-side=left]').click();
    if (task === 'pair') break;
  }
  await page.locator('.study-leave').click();
  found.push(...await axeFindings(page, 'guard code'));
  await page.locator('#study-guard-input').fill(GUARD);
  await page.keyboard.press('Enter');
  await expect(page.locator('#study-results')).toBeVisible();
  found.push(...await axeFindings(page, 'results'));
  expect(found).toEqual([]);
});
