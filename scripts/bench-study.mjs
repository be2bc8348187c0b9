/** The study figures of `npm run bench`: how well the psychometric fit (src/study/) recovers the
 * point of subjective equality and the just-noticeable difference of simulated observers of
 * known PSE (−5…+5 % BMI), JND (4…7 % BMI) and lapse rate (0…4 %), 200 sessions of 60
 * constant-stimuli trials (10 levels, −22.5…+22.5 % BMI). The TypeScript modules are bundled
 * with esbuild (Vite's own) and run here in Node, as they would in the page.
 *   psychometric_pse_error_pct   mean |PSE − true PSE|, % BMI
 *   psychometric_jnd_error_rel   mean |JND − true JND| / true JND */
import { build } from 'esbuild';

export const STUDY_SEED = 20261224;
const SESSIONS = 200;
const TRIALS = 60;

export const studyTargets = {
  psychometric_pse_error_pct: ['≤ 1', (v) => v <= 1],
  psychometric_jnd_error_rel: ['≤ 0.2', (v) => v <= 0.2],
};

async function loadStudy() {
  const bundled = await build({ entryPoints: ['src/study/simulatedObserver.ts'], bundle: true, format: 'esm',
    platform: 'neutral', write: false, logLevel: 'silent' });
  return import(`data:text/javascript;base64,${Buffer.from(bundled.outputFiles[0].text).toString('base64')}`);
}

export async function benchStudy(notes) {
  const { simulatedRecovery } = await loadStudy();
  const started = performance.now();
  const figures = simulatedRecovery({ sessions: SESSIONS, trials: TRIALS, seed: STUDY_SEED });
  notes.push(`study: ${figures.sessions} simulated sessions of ${TRIALS} constant-stimuli trials (seed ${STUDY_SEED}), `
    + `${figures.failures} not fitted, ${Math.round(performance.now() - started)} ms`);
  return {
    psychometric_pse_error_pct: +figures.pseErrorPct.toFixed(2),
    psychometric_jnd_error_rel: +figures.jndErrorRel.toFixed(3),
  };
}
