/** What a session's files say about where they came from, and the files themselves: the app's
 * version, the model bundle's hash, the CSV of the trials and the session JSON with the
 * conditions the page added (the screen calibration, the other identity's match). */
import { version } from '../../../package.json';
import { protocolSha256 } from '../../study/protocol';
import { sessionJson, trialsCsv, type StudySession } from '../../study/trialLog';
import type { OtherIdentityMatch } from './studyBodies';

export const APP_VERSION: string = version;

/** The screen's scale for life-size bodies; null until it is calibrated. */
export interface ScreenCalibration {
  pxPerCm: number | null;
}

/** SHA-256 of the bundle's manifest.json text. The manifest lists the sha256 of every file of
 * the bundle (and the page checks each file against it), so its hash names the whole bundle. */
export async function bundleSha256(modelsUrl: string): Promise<string> {
  const response = await fetch(new URL('manifest.json', modelsUrl));
  if (!response.ok) throw new Error(`manifest.json: HTTP ${response.status}`);
  return protocolSha256(await response.text());
}

/** The name both files of a session start with: participant, protocol, start time. */
export function sessionFileStem(session: StudySession): string {
  const stamp = new Date(session.startedAtMs).toISOString().replace(/[:.]/g, '-');
  return `${session.participantCode}_${session.protocolId}_${stamp}`;
}

export function sessionCsv(session: StudySession): string {
  return trialsCsv(session);
}

/** The session JSON of the study layer, with the page's conditions beside it. */
export function sessionDocument(session: StudySession, extras: {
  sessionSeed: number;
  screenCalibration: ScreenCalibration;
  otherIdentity: OtherIdentityMatch | null;
  bundleHash: 'sha256 of manifest.json text';
}): string {
  const document = JSON.parse(sessionJson(session)) as Record<string, unknown>;
  return JSON.stringify({ ...document, ...extras }, null, 2);
}
