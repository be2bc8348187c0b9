/** The study mode: a "Study" button in the top bar opens the clinician's dialog (set-up, then the
 * results and the downloads of a session); Start hands the screen to the participant view, which
 * runs the protocol's trials and comes back only with the guard code. The participant's own body
 * is shown again when the session ends. */
import type { Protocol } from '../../study/protocol';
import { summarizeSession } from '../../study/summary';
import type { StudySession } from '../../study/trialLog';
import { downloadFile } from '../../io/download';
import type { AppHub } from '../hub';
import { language, t } from '../i18n';
import { kioskSettings } from '../kiosk';
import { element } from '../panels/dom';
import { setStatureAndWeight } from './bodyFromMeasures';
import { LiveWords } from './liveWords';
import { ParticipantView } from './participantView';
import { mountStudyResults } from './results/resultsView';
import { SessionAborted, SessionRunner } from './sessionRunner';
import { APP_VERSION, bundleSha256, sessionCsv, sessionDocument, sessionFileStem, type ScreenCalibration } from './sessionFiles';
import { SetupForm, type SessionSetup } from './setupForm';
import { StudyBodies, type OtherIdentityMatch } from './studyBodies';
import { TrialPlan } from './trialPlan';
import type { WeightControl } from './weightControl';
import './study.css';

export interface StudyModeOptions {
  /** Where the study button goes (the top bar). */
  buttonHost: HTMLElement;
  /** The view's area: the participant view lies over it. */
  viewArea: HTMLElement;
  /** public/protocols/ as served. */
  protocolsUrl: string;
}

interface FinishedSession {
  session: StudySession;
  complete: boolean;
  seed: number;
  calibration: ScreenCalibration;
  other: OtherIdentityMatch | null;
  protocol: Protocol;
}

function randomSeed(): number {
  return crypto.getRandomValues(new Uint32Array(1))[0];
}

export function mountStudyMode(hub: AppHub, weight: WeightControl | null, options: StudyModeOptions): void {
  const words = new LiveWords();
  const w = (key: string): Text => words.text(() => t(key));
  const open = element('button', { type: 'button', id: 'study-open' }, w('study.open'));
  words.attribute(open, 'title', () => t('study.openTitle'));
  options.buttonHost.appendChild(open);
  const dialog = element('dialog', { className: 'study-dialog', id: 'study-dialog' });
  dialog.setAttribute('aria-labelledby', 'study-dialog-title');
  const form = new SetupForm(words, options.protocolsUrl, () => hub.scanActive);
  const kioskProtocol = kioskSettings()?.protocol;
  if (kioskProtocol) form.lockProtocol(kioskProtocol);
  const status = element('p', { className: 'study-status', id: 'study-status', role: 'status' });
  const start = element('button', { type: 'button', id: 'study-start', className: 'study-primary' }, w('study.start'));
  const close = element('button', { type: 'button', id: 'study-close' }, w('study.close'));
  const setupSection = element('section', { className: 'study-setup-section' }, form.root,
    element('div', { className: 'study-actions' }, start, close));
  const results = element('section', { className: 'study-results', id: 'study-results', hidden: true });
  dialog.append(element('h2', { id: 'study-dialog-title' }, w('study.setupTitle')), setupSection, status, results);
  document.body.appendChild(dialog);

  /** What the set-up did to the body, said with the results. */
  let bodyNote: (() => string) | null = null;
  let running: { runner: SessionRunner; bodies: StudyBodies; participant: ParticipantView; setup: SessionSetup; seed: number } | null = null;

  /** The results shown, worded again when the language changed while the dialog was shut. */
  let lastResults: FinishedSession | null = null;
  let resultsLanguage = language();

  open.addEventListener('click', () => {
    form.refresh();
    words.refresh();
    if (lastResults && resultsLanguage !== language()) showResults(lastResults);
    if (!dialog.open) dialog.showModal();
  });
  close.addEventListener('click', () => dialog.close());

  start.addEventListener('click', () => void begin());

  async function begin(): Promise<void> {
    words.set(status, null);
    bodyNote = null;
    const setup = form.collect();
    if (!setup) return;
    if (!weight) {
      words.set(status, () => t('study.noWeight'));
      return;
    }
    if (hub.modelPending || !hub.shown.readouts) {
      words.set(status, () => t('study.modelPending'));
      return;
    }
    start.disabled = true;
    words.set(status, () => t('study.preparing'));
    try {
      if (setup.body.kind === 'measures') {
        words.set(status, () => t('study.settingBody'));
        const measured = await setStatureAndWeight(hub, weight, setup.body.statureCm, setup.body.weightKg);
        if (Math.abs(measured.bmiShortfallPct) > 1) {
          // The clinician decides: the body is set as far as the dial goes, and nothing starts.
          words.set(status, () => t('study.bmiShort', { bmi: measured.bmi, short: Math.abs(measured.bmiShortfallPct) }));
          return;
        }
        bodyNote = () => t('study.measuredBody', { statureCm: measured.statureCm, bmi: measured.bmi });
      }
      const bundle = await bundleSha256(hub.modelsUrl);
      const seed = randomSeed();
      const bodies = new StudyBodies(hub, weight, (seed ^ 0x5bd1e995) >>> 0, setup.calibration.pxPerCm);
      await bodies.begin();
      const participant = new ParticipantView(options.viewArea, bodies, hub.view.renderer.domElement,
        (code) => code === setup.guardCode, () => void leave());
      const plan = new TrialPlan(setup.protocol, seed, weight.range);
      const runner = new SessionRunner(plan, {
        sessionId: crypto.randomUUID(), participantCode: setup.participantCode, protocolId: setup.protocol.id,
        protocolSha256: setup.protocolSha256, appVersion: APP_VERSION, bundleSha256: bundle,
      }, participant);
      runner.onTrial = (_, p) => participant.setProgress(p.progress);
      const ownBmi = bodies.ownBmi;
      if (ownBmi !== null) runner.session.participantBmi = ownBmi;
      if (setup.calibration.pxPerCm !== null) runner.session.displayPxPerCm = setup.calibration.pxPerCm;
      running = { runner, bodies, participant, setup, seed };
      dialog.close();
      words.set(status, null);
      participant.show();
      try {
        await runner.run();
        participant.finished();
      } catch (error) {
        if (!(error instanceof SessionAborted)) throw error;
      }
    } catch (error) {
      const reason = error instanceof Error ? error.message : String(error);
      const started = running !== null;
      await leave();
      words.set(status, () => t(started ? 'study.sessionFailed' : 'study.startFailed', { reason }));
    } finally {
      start.disabled = false;
    }
  }

  /** Back to the clinician: the session ends (broken off if trials remain), the participant's
   * body is restored and the results are shown. */
  async function leave(): Promise<void> {
    const current = running;
    if (!current) return;
    running = null;
    const complete = current.runner.session.endedAtMs !== null;
    if (!complete) current.runner.abort();
    current.participant.hide();
    current.participant.root.remove();
    if (!dialog.open) dialog.showModal();
    await current.bodies.end().catch(() => undefined);
    showResults({ session: current.runner.session, complete, seed: current.seed, calibration: current.setup.calibration,
      other: current.bodies.match, protocol: current.setup.protocol });
    form.clearParticipant();
  }

  function showResults(done: FinishedSession): void {
    lastResults = done;
    resultsLanguage = language();
    const { session } = done;
    const timedOut = session.trials.filter((trial) => trial.outcome === 'timed-out').length;
    const stem = sessionFileStem(session);
    const csv = element('button', { type: 'button', id: 'study-download-csv' }, t('study.downloadCsv'));
    csv.addEventListener('click', () => downloadFile(`${stem}.csv`, sessionCsv(session), 'text/csv'));
    const json = element('button', { type: 'button', id: 'study-download-json' }, t('study.downloadJson'));
    json.addEventListener('click', () => downloadFile(`${stem}.json`, sessionDocument(session, {
      sessionSeed: done.seed, screenCalibration: done.calibration, otherIdentity: done.other, bundleHash: 'sha256 of manifest.json text',
    }), 'application/json'));
    const again = element('button', { type: 'button', id: 'study-new' }, t('study.newSession'));
    again.addEventListener('click', () => {
      words.set(status, null);
      lastResults = null;
      results.hidden = true;
      setupSection.hidden = false;
    });
    const lines: HTMLElement[] = [
      element('p', { id: 'study-results-line' }, done.complete
        ? t('study.resultsComplete', { trials: session.trials.length, timedOut })
        : t('study.resultsBroken', { trials: session.trials.length, timedOut })),
      element('p', {}, t('study.bodyRestored')),
    ];
    if (bodyNote) lines.push(element('p', {}, bodyNote()));
    if (done.other) {
      lines.push(element('p', {}, t('study.resultsOther', { otherCm: done.other.otherStatureCm, ownCm: done.other.participantStatureCm,
        otherBmi: done.other.otherBmi, ownBmi: done.other.participantBmi })));
    }
    const summary = element('div', { className: 'study-summary', id: 'study-summary' });
    try {
      mountStudyResults(summary, session, summarizeSession(session, { protocol: done.protocol }));
    } catch (error) {
      // The downloads hold every trial whatever the summary makes of them.
      summary.replaceChildren(element('p', { role: 'alert' }, t('study.summaryFailed', { reason: error instanceof Error ? error.message : String(error) })));
    }
    results.replaceChildren(...lines,
      element('div', { className: 'study-actions' }, csv, json, again), summary);
    setupSection.hidden = true;
    results.hidden = false;
    csv.focus();
  }
}
