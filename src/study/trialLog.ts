/** The record of every trial of a study session, and the CSV and JSON files it is saved as.
 *
 * One CSV row per trial, long format, so R, SPSS or a spreadsheet reads it without reshaping;
 * every row repeats the session's identifiers so rows of many sessions can be concatenated and
 * still say where they came from. The participant is named only by a pseudonymous code.
 *
 * Columns, in this fixed order (TRIAL_CSV_COLUMNS); an empty cell means "does not apply":
 *  1 session_id        the study session
 *  2 participant_code  pseudonymous code, never a name
 *  3 protocol_id       `id` of the protocol file
 *  4 protocol_sha256   SHA-256 of the protocol file's exact text
 *  5 app_version       version of this app
 *  6 bundle_sha256     SHA-256 of the body model bundle
 *  7 block_index       0-based, as in the protocol's `blocks[i]`
 *  8 block_kind        `adjustment` or `forced-choice`
 *  9 trial_index       0-based within the block
 * 10 identity          `own` or `other`
 * 11 view              `front`, `side` or `turntable`
 * 12 display           forced choice: `single` or `pair`
 * 13 stimulus_pct      forced choice: the body change shown; adjustment: the dial's start offset
 * 14 response_pct      adjustment: the dial's final value
 * 15 choice            forced choice: `heavier`/`thinner` (single) or `left`/`right` (pair)
 * 16 altered_side      pair display: where the altered body stood, `left` or `right`
 * 17 outcome           `responded` or `timed-out`
 * 18 response_time_ms  from the stimulus on screen to the answer or confirmed dial
 * 19 started_at        ISO 8601, UTC
 * 20 ended_at          ISO 8601, UTC
 * 21 trajectory        adjustment: `t_ms:value` pairs joined by `;`, t from trial start
 * 22 view_changes      how often the participant turned or switched the view
 *
 * All body values are % of the participant's BMI, positive heavier. Numbers are written with a
 * dot decimal whatever the locale, CSV follows RFC 4180 (CRLF, quotes only where needed). */
import type { ForcedChoiceDisplay, Identity, View } from './protocol';

export const SESSION_FORMAT = 'tailorme-session/1';

export const TRIAL_CSV_COLUMNS = [
  'session_id', 'participant_code', 'protocol_id', 'protocol_sha256', 'app_version', 'bundle_sha256',
  'block_index', 'block_kind', 'trial_index', 'identity', 'view', 'display',
  'stimulus_pct', 'response_pct', 'choice', 'altered_side', 'outcome', 'response_time_ms',
  'started_at', 'ended_at', 'trajectory', 'view_changes',
] as const;
export type TrialCsvColumn = (typeof TRIAL_CSV_COLUMNS)[number];

/** Decimals kept in % BMI and millisecond cells: far below what a dial or a clock resolves, and
 * it keeps binary noise such as 0.30000000000000004 out of the file. */
const DECIMALS = 6;
/** Trajectories are long; three decimals of % BMI are still finer than one pixel of the dial. */
const TRAJECTORY_DECIMALS = 3;

/** What identifies a session; repeated on every CSV row. */
export interface SessionInfo {
  sessionId: string;
  participantCode: string;
  protocolId: string;
  protocolSha256: string;
  appVersion: string;
  bundleSha256: string;
}

export type Outcome = 'responded' | 'timed-out';
export type ForcedChoiceAnswer = 'heavier' | 'thinner' | 'left' | 'right';
export type Side = 'left' | 'right';

/** One dial position during an adjustment, `tMs` after the trial started. */
export interface TrajectoryPoint {
  tMs: number;
  valuePct: number;
}

interface TrialBase {
  blockIndex: number;
  trialIndex: number;
  identity: Identity;
  view: View;
  outcome: Outcome;
  /** Null when the participant did not answer in time. */
  responseTimeMs: number | null;
  /** Epoch milliseconds; written as ISO time stamps. */
  startedAtMs: number;
  endedAtMs: number;
  viewChanges: number;
}

export interface AdjustmentTrial extends TrialBase {
  blockKind: 'adjustment';
  startOffsetPct: number;
  /** Where the dial stood when confirmed, or when time ran out. */
  finalPct: number;
  trajectory: TrajectoryPoint[];
}

export interface ForcedChoiceTrial extends TrialBase {
  blockKind: 'forced-choice';
  display: ForcedChoiceDisplay;
  stimulusPct: number;
  /** Null when the participant did not answer in time. */
  choice: ForcedChoiceAnswer | null;
  /** Where the altered body stood in a pair display; null for a single display. */
  alteredSide: Side | null;
}

export type TrialRecord = AdjustmentTrial | ForcedChoiceTrial;

export interface StudySession extends SessionInfo {
  startedAtMs: number;
  /** Null while the session is running or when it was broken off. */
  endedAtMs: number | null;
  trials: TrialRecord[];
  /** The participant's own BMI in kg/m², when the clinician entered it: perceived bodies are
   * read against it (a body perception index means little without the BMI it was taken at). */
  participantBmi?: number;
  /** The screen's life-size calibration in CSS px per cm, when one was made. */
  displayPxPerCm?: number;
}

/** A number as a CSV or trajectory cell. A non-finite value is a fault upstream; it is refused
 * rather than written, since an empty cell would read as "does not apply". */
export function formatNumber(value: number, decimals = DECIMALS, what = 'a value'): string {
  if (!Number.isFinite(value)) throw new RangeError(`${what} must be a finite number, got ${value}`);
  // toFixed is locale-free; Number() drops trailing zeros and turns -0 into 0.
  const rounded = Number(value.toFixed(decimals));
  return String(rounded === 0 ? 0 : rounded);
}

export function formatTimestamp(epochMs: number, what = 'a time stamp'): string {
  if (!Number.isFinite(epochMs)) throw new RangeError(`${what} must be a finite time, got ${epochMs}`);
  return new Date(epochMs).toISOString();
}

/** `t_ms:value;t_ms:value…`, whole milliseconds, to keep a minute of dial turning in one cell. */
export function formatTrajectory(points: readonly TrajectoryPoint[], what = 'trajectory'): string {
  return points
    .map((p, i) => `${formatNumber(Math.round(p.tMs), 0, `${what}[${i}].tMs`)}:${formatNumber(p.valuePct, TRAJECTORY_DECIMALS, `${what}[${i}].valuePct`)}`)
    .join(';');
}

/** RFC 4180: a cell with a comma, quote or line break goes in quotes, its quotes doubled. */
export function csvCell(text: string): string {
  return /[",\r\n]/.test(text) ? `"${text.replace(/"/g, '""')}"` : text;
}

/** The cells of one trial, in column order, before quoting. */
export function trialCells(info: SessionInfo, trial: TrialRecord): Record<TrialCsvColumn, string> {
  const where = `block ${trial.blockIndex} trial ${trial.trialIndex}`;
  const num = (value: number | null, field: string): string => (value === null ? '' : formatNumber(value, DECIMALS, `${where}: ${field}`));
  const byKind = trial.blockKind === 'adjustment'
    ? {
      display: '', stimulus_pct: num(trial.startOffsetPct, 'startOffsetPct'), response_pct: num(trial.finalPct, 'finalPct'),
      choice: '', altered_side: '', trajectory: formatTrajectory(trial.trajectory, `${where}: trajectory`),
    }
    : {
      display: trial.display, stimulus_pct: num(trial.stimulusPct, 'stimulusPct'), response_pct: '',
      choice: trial.choice ?? '', altered_side: trial.alteredSide ?? '', trajectory: '',
    };
  return {
    ...byKind,
    session_id: info.sessionId,
    participant_code: info.participantCode,
    protocol_id: info.protocolId,
    protocol_sha256: info.protocolSha256,
    app_version: info.appVersion,
    bundle_sha256: info.bundleSha256,
    block_index: formatNumber(trial.blockIndex, 0, `${where}: blockIndex`),
    block_kind: trial.blockKind,
    trial_index: formatNumber(trial.trialIndex, 0, `${where}: trialIndex`),
    identity: trial.identity,
    view: trial.view,
    outcome: trial.outcome,
    response_time_ms: num(trial.responseTimeMs, 'responseTimeMs'),
    started_at: formatTimestamp(trial.startedAtMs, `${where}: startedAtMs`),
    ended_at: formatTimestamp(trial.endedAtMs, `${where}: endedAtMs`),
    view_changes: formatNumber(trial.viewChanges, 0, `${where}: viewChanges`),
  };
}

/** The session's trials as a CSV file: a header row, then one row per trial, CRLF line ends. */
export function trialsCsv(session: StudySession): string {
  const rows = [TRIAL_CSV_COLUMNS.join(',')];
  for (const trial of session.trials) {
    const cells = trialCells(session, trial);
    rows.push(TRIAL_CSV_COLUMNS.map((column) => csvCell(cells[column])).join(','));
  }
  return `${rows.join('\r\n')}\r\n`;
}

/** The whole session as one JSON document: the identifiers once, then every trial with its full
 * trajectory, for archiving and re-analysis beside the flat CSV. */
export function sessionJson(session: StudySession): string {
  const stamp = (ms: number | null, what: string): string | null => (ms === null ? null : formatTimestamp(ms, what));
  const finite = (value: number | null, what: string): number | null => {
    // JSON.stringify would silently write NaN as null, which reads as "no answer".
    if (value !== null && !Number.isFinite(value)) throw new RangeError(`${what} must be a finite number, got ${value}`);
    return value;
  };
  const trials = session.trials.map((trial) => {
    const where = `block ${trial.blockIndex} trial ${trial.trialIndex}`;
    const common = {
      blockIndex: trial.blockIndex, blockKind: trial.blockKind, trialIndex: trial.trialIndex,
      identity: trial.identity, view: trial.view, outcome: trial.outcome,
      responseTimeMs: finite(trial.responseTimeMs, `${where}: responseTimeMs`),
      startedAt: stamp(trial.startedAtMs, `${where}: startedAtMs`),
      endedAt: stamp(trial.endedAtMs, `${where}: endedAtMs`),
      viewChanges: trial.viewChanges,
    };
    if (trial.blockKind === 'adjustment') {
      return {
        ...common,
        startOffsetPct: finite(trial.startOffsetPct, `${where}: startOffsetPct`),
        finalPct: finite(trial.finalPct, `${where}: finalPct`),
        trajectory: trial.trajectory.map((p, i) => [
          finite(p.tMs, `${where}: trajectory[${i}].tMs`), finite(p.valuePct, `${where}: trajectory[${i}].valuePct`),
        ]),
      };
    }
    return {
      ...common, display: trial.display, stimulusPct: finite(trial.stimulusPct, `${where}: stimulusPct`),
      choice: trial.choice, alteredSide: trial.alteredSide,
    };
  });
  return JSON.stringify({
    format: SESSION_FORMAT,
    sessionId: session.sessionId,
    participantCode: session.participantCode,
    protocol: { id: session.protocolId, sha256: session.protocolSha256 },
    appVersion: session.appVersion,
    bundleSha256: session.bundleSha256,
    startedAt: stamp(session.startedAtMs, 'session startedAtMs'),
    endedAt: stamp(session.endedAtMs, 'session endedAtMs'),
    ...(session.participantBmi === undefined ? {} : { participantBmi: finite(session.participantBmi, 'participantBmi') }),
    ...(session.displayPxPerCm === undefined ? {} : { displayPxPerCm: finite(session.displayPxPerCm, 'displayPxPerCm') }),
    trials,
  }, null, 2);
}
