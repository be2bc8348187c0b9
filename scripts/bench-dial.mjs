/** The weight dial's figures of `npm run bench`, measured in the page on bodies of the model
 * spread over the training population's BMI range (its data report's): 400 seeded random bodies
 * (2σ, everything) are decoded, and for 50 BMI values evenly spaced over that range the nearest
 * one is taken; each is turned to
 * −30 … +30 % of its BMI in steps of 5 % (the dial's own path, src/model/weightPath.ts).
 *   bmi_dial_error_pct          {mean, max} of |measured − asked|, BMI percentage points, on the
 *                               body shown once it settles (readouts after the collision step)
 *   bmi_dial_wrap_motion_mm     largest move of the skeleton wrap outside region E (mm)
 *   bmi_dial_stature_change_mm  largest |stature − base stature| (mm)
 *   bmi_dial_ms_p50             dial value asked → the new body's layers in the buffers (ms)
 *   bmi_dial_frame_ms_p50       the same, until the next frame is drawn (software WebGL here)
 *   bmi_dial_prepare_ms_p50     a body's path set up on the dial's first turn (ms) */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { benchBase, commandOptions, percentile, startBench } from './bench-page.mjs';

export const DIAL_SEED = 20261224;
const CANDIDATES = 400;
const BODIES = 50;
const PERCENTS = [-30, -25, -20, -15, -10, -5, 5, 10, 15, 20, 25, 30];

/** The training population's BMI range of a sex, from its data report. */
function populationBmiRange(sex) {
  const report = JSON.parse(readFileSync(`training/reports/data-report-${sex}.json`, 'utf8'));
  return { min: report.bmi.min, max: report.bmi.max };
}

export const dialTargets = {
  bmi_dial_error_pct: ['mean ≤ 0.5, max ≤ 1.5', (v) => v.mean <= 0.5 && v.max <= 1.5],
  bmi_dial_wrap_motion_mm: ['= 0', (v) => v === 0],
  bmi_dial_stature_change_mm: ['≤ 2', (v) => v <= 2],
  bmi_dial_ms_p50: ['≤ 50', (v) => v <= 50],
  bmi_dial_frame_ms_p50: ['', null],
  bmi_dial_prepare_ms_p50: ['', null],
};

export async function benchDial(page, { notes, sex, bodies = BODIES, candidates = CANDIDATES }) {
  const bmiRange = populationBmiRange(sex);
  const started = performance.now();
  const measured = await page.evaluate(async ({ seed, candidates, bodies, percents, bmiRange }) => {
    const hook = window.__tailorme;
    const codes = hook.scan.randomCodes(candidates, 2, seed, 'all');
    hook.pauseRendering(true); // ranking needs the readouts only
    const ranked = [];
    for (const code of codes) {
      await hook.timeDecode(code, 'readouts');
      ranked.push({ code, bmi: hook.readouts().bmi });
    }
    hook.pauseRendering(false);
    // Spread over the training population's BMI range (bodies of 2σ draws beyond it, BMI 7 or
    // 60, are no body the model was made for): evenly spaced in BMI, the nearest candidate each.
    const inRange = ranked.filter((body) => body.bmi >= bmiRange.min && body.bmi <= bmiRange.max).sort((a, b) => a.bmi - b.bmi);
    const chosen = [];
    for (let i = 0; i < bodies && inRange.length > 0; i++) {
      const target = inRange[0].bmi + (i * (inRange[inRange.length - 1].bmi - inRange[0].bmi)) / Math.max(1, bodies - 1);
      let best = 0;
      inRange.forEach((body, k) => { if (Math.abs(body.bmi - target) < Math.abs(inRange[best].bmi - target)) best = k; });
      chosen.push(inRange.splice(best, 1)[0]);
    }
    const nextFrame = (after) => new Promise((resolve) => {
      const poll = () => (hook.info().framesRendered > after ? resolve(performance.now()) : requestAnimationFrame(poll));
      requestAnimationFrame(poll);
    });
    // Every wait has a deadline, so a stuck step fails the bench with its name instead of hanging.
    const within = (what, promise, ms = 60_000) => Promise.race([promise,
      new Promise((_, reject) => setTimeout(() => reject(new Error(`weight dial bench: ${what} took over ${ms / 1000} s`)), ms))]);
    const out = [];
    for (const body of chosen) {
      await within('a body decoded', hook.timeDecode(body.code));
      await within('the body idle', hook.whenIdle());
      await within('the body\'s bones', hook.whenBonesReady());
      const base = hook.readouts();
      const baseWrap = hook.skeletonWrapVertices();
      const prepareStarted = performance.now();
      const prepared = await within('the dial prepared', hook.weight(0, true));
      await within('the prepared body\'s bones', hook.whenBonesReady());
      const prepareMs = performance.now() - prepareStarted;
      const turns = [];
      for (const percent of percents) {
        const frames = hook.info().framesRendered;
        const askedAt = performance.now();
        const { outcome, drawnMs } = await within(`the dial at ${percent} %`, hook.weight(percent));
        // Past what the model reaches for this body the code is the last one again: nothing to draw.
        const unchanged = drawnMs === 0;
        const frameAt = unchanged ? askedAt : await within('a frame drawn', nextFrame(frames));
        await within('the turned body idle', hook.whenIdle());
        const shown = hook.readouts();
        const wrap = hook.skeletonWrapVertices();
        let wrapMotion = 0;
        for (let i = 0; i < wrap.length; i++) wrapMotion = Math.max(wrapMotion, Math.abs(wrap[i] - baseWrap[i]));
        turns.push({ percent, unchanged, reached: outcome.reachedPercent, measured: 100 * (shown.bmi / base.bmi - 1),
          statureMm: 10 * (shown.heightCm - base.heightCm), wrapMotionMm: 1000 * wrapMotion, drawnMs, frameMs: frameAt - askedAt,
          reach: outcome.reach });
      }
      out.push({ baseBmi: base.bmi, prepareMs, buildMs: prepared.outcome.buildMs, turns });
    }
    return out;
  }, { seed: DIAL_SEED, candidates, bodies, percents: PERCENTS, bmiRange });
  const turns = measured.flatMap((body) => body.turns.map((turn) => ({ ...turn, baseBmi: body.baseBmi })));
  const errors = turns.map((turn) => Math.abs(turn.measured - turn.percent));
  const beyondReach = turns.filter((turn) => turn.percent < turn.reach.min || turn.percent > turn.reach.max);
  const worst = turns.reduce((a, b) => (Math.abs(b.measured - b.percent) > Math.abs(a.measured - a.percent) ? b : a));
  const bmis = measured.map((body) => body.baseBmi);
  notes.push(`weight dial: ${measured.length} bodies of BMI ${Math.min(...bmis).toFixed(1)}–${Math.max(...bmis).toFixed(1)} kg/m² `
    + `(seed ${DIAL_SEED}, ${candidates} candidates at 2σ ranked by BMI), ${PERCENTS.length} dial values each; `
    + `${beyondReach.length} of ${turns.length} asked beyond what the model reaches for that body; worst |error| `
    + `${Math.abs(worst.measured - worst.percent).toFixed(2)} points at ${worst.percent} % on a body of BMI ${worst.baseBmi.toFixed(1)} `
    + `(reach ${worst.reach.min.toFixed(1)} … ${worst.reach.max.toFixed(1)} %); mean |error| of the dial's own measure `
    + `(before the collision step) ${(turns.reduce((s, t) => s + Math.abs(t.reached - t.percent), 0) / turns.length).toFixed(3)}; `
    + `${Math.round((performance.now() - started) / 1000)} s`);
  return {
    bmi_dial_error_pct: { mean: +(errors.reduce((s, e) => s + e, 0) / errors.length).toFixed(3), max: +Math.max(...errors).toFixed(3) },
    bmi_dial_wrap_motion_mm: +Math.max(...turns.map((t) => t.wrapMotionMm)).toFixed(3),
    bmi_dial_stature_change_mm: +Math.max(...turns.map((t) => Math.abs(t.statureMm))).toFixed(2),
    bmi_dial_ms_p50: +percentile(turns.filter((t) => !t.unchanged).map((t) => t.drawnMs), 50).toFixed(1),
    bmi_dial_frame_ms_p50: +percentile(turns.filter((t) => !t.unchanged).map((t) => t.frameMs), 50).toFixed(1),
    bmi_dial_prepare_ms_p50: +percentile(measured.map((b) => b.prepareMs), 50).toFixed(1),
    bmi_dial_bodies: measured.length,
    bmi_dial_base_bmi: { min: +Math.min(...bmis).toFixed(1), max: +Math.max(...bmis).toFixed(1) },
  };
}

/** `node scripts/bench-dial.mjs [--sex S] [--bodies N] [--candidates N] [--no-build]`: the dial's figures alone. */
async function main() {
  const option = commandOptions();
  const sex = option('sex', 'female');
  const { browser, close } = await startBench({ build: !process.argv.includes('--no-build') });
  try {
    const page = await browser.newPage();
    await page.goto(`${benchBase}#sex=${sex}`);
    await page.waitForFunction(() => window.__tailorme !== undefined, null, { timeout: 120_000 });
    await page.evaluate(() => window.__tailorme.whenBonesReady());
    const notes = [];
    const figures = await benchDial(page, { notes, sex, bodies: Number(option('bodies', BODIES)), candidates: Number(option('candidates', CANDIDATES)) });
    console.log(JSON.stringify({ sex, ...figures, notes }, null, 2));
  } finally {
    await close();
  }
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) await main();
