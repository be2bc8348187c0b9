/** The study results and the calibration on the page's test hook (window.__tailorme.results):
 * end-to-end tests hand in a session object and read the view the clinician would see. */
import { summarizeSession, type SessionSummary, type SummaryOptions } from '../../study/summary';
import type { StudySession } from '../../study/trialLog';
import type { AppHub } from '../hub';
import { openCalibrationDialog } from './calibrationDialog';
import { showLifeSize } from './calibrationLifeSize';
import { mountStudyResults } from './results/resultsView';

export interface ResultsTestHook {
  /** Summarizes `session` and shows its results in a panel over the page. */
  show(session: StudySession, options?: SummaryOptions): SessionSummary;
  /** Opens the calibration dialog; resolves with its px per cm, or null when cancelled. */
  calibrate(initialPxPerCm?: number): Promise<number | null>;
  /** Shows the body shown at life size for `pxPerCm`; rejects before the first body. */
  showLifeSize(pxPerCm: number): { scale: number; distanceM: number; bodyHeightPx: number; message: string };
}

export function resultsTestHook(hub: AppHub): ResultsTestHook {
  return {
    show: (session, options) => {
      const summary = summarizeSession(session, options);
      let host = document.getElementById('study-results-host');
      if (!host) {
        host = document.createElement('div');
        host.id = 'study-results-host';
        Object.assign(host.style, { position: 'fixed', inset: '0', overflow: 'auto', background: '#fff', padding: '1rem', zIndex: '10' });
        document.body.append(host);
      }
      mountStudyResults(host, session, summary);
      return summary;
    },
    calibrate: (initialPxPerCm) => openCalibrationDialog({ initialPxPerCm }),
    showLifeSize: (pxPerCm) => {
      const readouts = hub.shown.readouts;
      if (!readouts) throw new Error('no body is shown yet');
      const { plan, message } = showLifeSize(hub.view, pxPerCm, readouts.heightCm / 100);
      return { scale: plan.scale, distanceM: plan.distanceM, bodyHeightPx: plan.bodyHeightPx, message };
    },
  };
}
