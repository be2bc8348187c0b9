/** The trial log is the study's data: every column must say what its documentation says, a
 * participant code or instruction with commas, quotes or line breaks must not shift a column,
 * numbers must read the same in any locale, and what is written must read back unchanged. */
import { describe, expect, it } from 'vitest';
import {
  csvCell, formatNumber, sessionJson, trialCells, trialsCsv, TRIAL_CSV_COLUMNS,
  type AdjustmentTrial, type ForcedChoiceTrial, type StudySession,
} from '../../src/study/trialLog';

const T0 = Date.UTC(2026, 11, 24, 9, 30, 0);

const adjustmentTrial: AdjustmentTrial = {
  blockKind: 'adjustment', blockIndex: 0, trialIndex: 2, identity: 'own', view: 'turntable',
  outcome: 'responded', responseTimeMs: 15234.5, startedAtMs: T0, endedAtMs: T0 + 15300, viewChanges: 3,
  startOffsetPct: -18.25, finalPct: 4.1,
  trajectory: [{ tMs: 0, valuePct: -18.25 }, { tMs: 812.4, valuePct: -10 }, { tMs: 15234.5, valuePct: 4.1 }],
};
const singleTrial: ForcedChoiceTrial = {
  blockKind: 'forced-choice', blockIndex: 1, trialIndex: 0, identity: 'other', view: 'front',
  outcome: 'responded', responseTimeMs: 930, startedAtMs: T0 + 60000, endedAtMs: T0 + 61000, viewChanges: 0,
  display: 'single', stimulusPct: 7.5, choice: 'heavier', alteredSide: null,
};
const pairTimedOut: ForcedChoiceTrial = {
  ...singleTrial, trialIndex: 1, identity: 'own', view: 'side', outcome: 'timed-out', responseTimeMs: null,
  display: 'pair', stimulusPct: 12, choice: null, alteredSide: 'left',
};

const session = (participantCode = 'P-017'): StudySession => ({
  sessionId: 's-2026-12-24-a', participantCode, protocolId: 'adjustment-own-ideal',
  protocolSha256: 'a'.repeat(64), appVersion: '0.1.0', bundleSha256: 'b'.repeat(64),
  startedAtMs: T0 - 1000, endedAtMs: null, trials: [adjustmentTrial, singleTrial, pairTimedOut],
});

const identifiers = {
  session_id: 's-2026-12-24-a', participant_code: 'P-017', protocol_id: 'adjustment-own-ideal',
  protocol_sha256: 'a'.repeat(64), app_version: '0.1.0', bundle_sha256: 'b'.repeat(64),
};

/** RFC 4180 as a reader sees it, written independently of the writer under test. */
function parseCsv(text: string): string[][] {
  const rows: string[][] = [];
  let row: string[] = [];
  let cell = '';
  let quoted = false;
  for (let i = 0; i < text.length; i++) {
    const ch = text[i];
    if (quoted) {
      if (ch === '"' && text[i + 1] === '"') { cell += '"'; i++; }
      else if (ch === '"') quoted = false;
      else cell += ch;
    } else if (ch === '"') quoted = true;
    else if (ch === ',') { row.push(cell); cell = ''; }
    else if (ch === '\r' && text[i + 1] === '\n') { row.push(cell); rows.push(row); row = []; cell = ''; i++; }
    else cell += ch;
  }
  if (cell !== '' || row.length > 0) { row.push(cell); rows.push(row); }
  return rows;
}

describe('trialsCsv', () => {
  it('starts with the documented header, in its fixed order', () => {
    const header = trialsCsv(session()).split('\r\n')[0];
    expect(header).toBe('session_id,participant_code,protocol_id,protocol_sha256,app_version,bundle_sha256,'
      + 'block_index,block_kind,trial_index,identity,view,display,stimulus_pct,response_pct,choice,altered_side,'
      + 'outcome,response_time_ms,started_at,ended_at,trajectory,view_changes');
    expect(header.split(',')).toEqual([...TRIAL_CSV_COLUMNS]);
  });

  it('writes one CRLF-terminated row per trial, each as wide as the header', () => {
    const text = trialsCsv(session());
    expect(text.endsWith('\r\n')).toBe(true);
    expect(text.replace(/\r\n/g, '')).not.toMatch(/[\r\n]/);
    const rows = parseCsv(text);
    expect(rows).toHaveLength(4);
    for (const row of rows) expect(row).toHaveLength(TRIAL_CSV_COLUMNS.length);
  });

  it('fills every column of an adjustment trial', () => {
    expect(trialCells(session(), adjustmentTrial)).toEqual({
      ...identifiers,
      block_index: '0', block_kind: 'adjustment', trial_index: '2', identity: 'own', view: 'turntable', display: '',
      stimulus_pct: '-18.25', response_pct: '4.1', choice: '', altered_side: '', outcome: 'responded',
      response_time_ms: '15234.5', started_at: '2026-12-24T09:30:00.000Z', ended_at: '2026-12-24T09:30:15.300Z',
      trajectory: '0:-18.25;812:-10;15235:4.1', view_changes: '3',
    });
  });

  it('fills every column of a single-display forced-choice trial', () => {
    expect(trialCells(session(), singleTrial)).toEqual({
      ...identifiers,
      block_index: '1', block_kind: 'forced-choice', trial_index: '0', identity: 'other', view: 'front', display: 'single',
      stimulus_pct: '7.5', response_pct: '', choice: 'heavier', altered_side: '', outcome: 'responded',
      response_time_ms: '930', started_at: '2026-12-24T09:31:00.000Z', ended_at: '2026-12-24T09:31:01.000Z',
      trajectory: '', view_changes: '0',
    });
  });

  it('leaves the answer empty when a pair trial timed out, but keeps where the altered body stood', () => {
    const cells = trialCells(session(), pairTimedOut);
    expect(cells).toMatchObject({ display: 'pair', stimulus_pct: '12', choice: '', altered_side: 'left', outcome: 'timed-out', response_time_ms: '' });
  });

  it('quotes a participant code with a comma, quotes and a line break, and reads it back', () => {
    const code = 'Müller, "A"\nward 3';
    const text = trialsCsv(session(code));
    expect(text.split('\r\n')[1]).toContain('"Müller, ""A""\nward 3"');
    const rows = parseCsv(text);
    expect(rows).toHaveLength(4);
    expect(rows.slice(1).map((r) => r[1])).toEqual([code, code, code]);
  });

  it('round-trips every cell of every row', () => {
    const s = session('P,"9"');
    const [header, ...rows] = parseCsv(trialsCsv(s));
    expect(header).toEqual([...TRIAL_CSV_COLUMNS]);
    rows.forEach((row, i) => {
      const cells = trialCells(s, s.trials[i]);
      expect(row).toEqual(TRIAL_CSV_COLUMNS.map((column) => cells[column]));
    });
  });

  it('refuses a value that is not a number rather than writing an empty cell', () => {
    const broken = { ...session(), trials: [{ ...singleTrial, stimulusPct: Number.NaN }] };
    expect(() => trialsCsv(broken)).toThrow(/block 1 trial 0: stimulusPct must be a finite number, got NaN/);
  });
});

describe('cells', () => {
  it.each([
    ['plain', 'plain'],
    ['a,b', '"a,b"'],
    ['say "heavier"', '"say ""heavier"""'],
    ['two\nlines', '"two\nlines"'],
    ['cr\rhere', '"cr\rhere"'],
    ['', ''],
  ])('csvCell(%j) is %j', (text, cell) => {
    expect(csvCell(text)).toBe(cell);
  });

  it.each([
    [12.5, '12.5'], [-4, '-4'], [0.1 + 0.2, '0.3'], [-0, '0'], [1e-7, '0'], [-0.0000004, '0'], [1234567.25, '1234567.25'],
  ])('formatNumber(%s) is %j, dot decimal and no exponent', (value, text) => {
    expect(formatNumber(value)).toBe(text);
    expect(text).toMatch(/^-?\d+(\.\d+)?$/);
  });

  it('does not follow the locale of the machine', () => {
    const original = Number.prototype.toLocaleString;
    Number.prototype.toLocaleString = function localeComma(this: number): string {
      return original.call(this, 'de-DE');
    };
    try {
      expect(formatNumber(12.5)).toBe('12.5');
      expect(trialCells(session(), adjustmentTrial).stimulus_pct).toBe('-18.25');
    } finally {
      Number.prototype.toLocaleString = original;
    }
  });
});

describe('sessionJson', () => {
  it('holds the identifiers once and every trial with its full trajectory', () => {
    const data = JSON.parse(sessionJson(session())) as {
      format: string; participantCode: string; protocol: { id: string; sha256: string };
      startedAt: string; endedAt: string | null; trials: Record<string, unknown>[];
    };
    expect(data.format).toBe('tailorme-session/1');
    expect(data.participantCode).toBe('P-017');
    expect(data.protocol).toEqual({ id: 'adjustment-own-ideal', sha256: 'a'.repeat(64) });
    expect(data.startedAt).toBe('2026-12-24T09:29:59.000Z');
    expect(data.endedAt).toBeNull();
    expect(data.trials).toHaveLength(3);
    expect(data.trials[0]).toMatchObject({
      blockKind: 'adjustment', startOffsetPct: -18.25, finalPct: 4.1,
      trajectory: [[0, -18.25], [812.4, -10], [15234.5, 4.1]], startedAt: '2026-12-24T09:30:00.000Z',
    });
    expect(data.trials[2]).toMatchObject({ display: 'pair', choice: null, alteredSide: 'left', responseTimeMs: null, outcome: 'timed-out' });
  });

  it('holds the participant\'s BMI and the screen calibration when the session has them, and nothing otherwise', () => {
    const data = JSON.parse(sessionJson({ ...session(), participantBmi: 21.5, displayPxPerCm: 38.25 })) as Record<string, unknown>;
    expect(data.participantBmi).toBe(21.5);
    expect(data.displayPxPerCm).toBe(38.25);
    const plain = JSON.parse(sessionJson(session())) as Record<string, unknown>;
    expect('participantBmi' in plain || 'displayPxPerCm' in plain).toBe(false);
    expect(() => sessionJson({ ...session(), participantBmi: Number.NaN })).toThrow(/participantBmi must be a finite number/);
  });

  it('refuses a value that JSON would silently turn into null', () => {
    const broken = { ...session(), trials: [{ ...adjustmentTrial, finalPct: Number.POSITIVE_INFINITY }] };
    expect(() => sessionJson(broken)).toThrow(/block 0 trial 2: finalPct must be a finite number/);
  });
});
