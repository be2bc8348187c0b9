/** Kiosk mode's settings: public/kiosk.json as a deployment writes it, and `?kiosk` in the
 * page's address. The file is checked field by field; each problem is named (as a catalog key
 * with its values, so the page says it in its language) and that field's default used.
 *
 *   {"enabled": true, "idleTimeoutS": 120, "idlePromptS": 20, "language": "de",
 *    "views": ["edit", "random", "readouts", "scan", "layers"], "protocol": "/protocols/x.json"}
 *
 * No file: kiosk mode is off (unless `?kiosk`). A file that cannot be read as a JSON object,
 * or whose `enabled` is not true or false, turns kiosk mode on: the file is there to set up a
 * kiosk, and a locked page is the safer failure in front of a patient. */
import { LANGUAGES, type Language } from '../i18n';

/** The parts of the page a kiosk may show (the files row is never shown in kiosk mode). */
export const KIOSK_VIEWS = ['edit', 'random', 'readouts', 'scan', 'layers'] as const;
export type KioskView = (typeof KIOSK_VIEWS)[number];

export interface KioskConfig {
  enabled: boolean;
  /** Seconds without a touch, click or key before the "Still there?" prompt. */
  idleTimeoutS: number;
  /** Seconds the prompt counts down before the page forgets the person. */
  idlePromptS: number;
  /** The page's language; null keeps the one the page chose. */
  language: Language | null;
  views: readonly KioskView[];
  /** A study protocol under /protocols/ that the kiosk runs, or null. */
  protocol: string | null;
}

/** A problem with the file: a catalog key of the kiosk area and its values. */
export interface KioskProblem {
  key: string;
  params: Record<string, string | number>;
}

export interface KioskReading {
  config: KioskConfig;
  problems: KioskProblem[];
}

export const IDLE_TIMEOUT_RANGE_S = { min: 10, max: 3600 } as const;
export const IDLE_PROMPT_RANGE_S = { min: 5, max: 120 } as const;

export const DEFAULT_KIOSK: KioskConfig = {
  enabled: false, idleTimeoutS: 120, idlePromptS: 20, language: null, views: KIOSK_VIEWS, protocol: null,
};

const FIELDS = ['enabled', 'idleTimeoutS', 'idlePromptS', 'language', 'views', 'protocol'] as const;
const PROTOCOL_PATH = /^\/?protocols\/[A-Za-z0-9][A-Za-z0-9._-]*\.json$/;

const problem = (key: string, params: Record<string, string | number> = {}): KioskProblem => ({ key, params });
const shown = (value: unknown): string => {
  const text = JSON.stringify(value) ?? String(value);
  return text.length > 40 ? `${text.slice(0, 37)}…` : text;
};

/** Reads the text of kiosk.json (null: no file). */
export function readKioskFile(text: string | null): KioskReading {
  if (text === null) return { config: DEFAULT_KIOSK, problems: [] };
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (error) {
    const reason = error instanceof SyntaxError ? error.message : String(error);
    return { config: { ...DEFAULT_KIOSK, enabled: true }, problems: [problem('problem.notJson', { reason })] };
  }
  return checkKioskConfig(json);
}

/** Checks a parsed kiosk.json. */
export function checkKioskConfig(json: unknown): KioskReading {
  if (typeof json !== 'object' || json === null || Array.isArray(json)) {
    return { config: { ...DEFAULT_KIOSK, enabled: true }, problems: [problem('problem.notObject')] };
  }
  const file = json as Record<string, unknown>;
  const problems: KioskProblem[] = [];
  const config: KioskConfig = { ...DEFAULT_KIOSK };
  for (const name of Object.keys(file)) {
    if (!(FIELDS as readonly string[]).includes(name)) problems.push(problem('problem.unknownField', { field: name, fields: FIELDS.join(', ') }));
  }
  if (typeof file.enabled === 'boolean') config.enabled = file.enabled;
  else {
    config.enabled = true;
    problems.push(problem(file.enabled === undefined ? 'problem.enabledMissing' : 'problem.enabledNotBoolean', { value: shown(file.enabled) }));
  }
  const seconds = (field: 'idleTimeoutS' | 'idlePromptS', range: { min: number; max: number }): void => {
    const value = file[field];
    if (value === undefined) return;
    if (typeof value !== 'number' || !Number.isFinite(value) || value < range.min || value > range.max) {
      problems.push(problem('problem.seconds', { field, value: shown(value), min: range.min, max: range.max, fallback: DEFAULT_KIOSK[field] }));
    } else config[field] = value;
  };
  seconds('idleTimeoutS', IDLE_TIMEOUT_RANGE_S);
  seconds('idlePromptS', IDLE_PROMPT_RANGE_S);
  if (file.language !== undefined) {
    if ((LANGUAGES as readonly unknown[]).includes(file.language)) config.language = file.language as Language;
    else problems.push(problem('problem.language', { value: shown(file.language), languages: LANGUAGES.join(', ') }));
  }
  if (file.views !== undefined) {
    const views = file.views;
    if (!Array.isArray(views) || views.length === 0) {
      problems.push(problem('problem.viewsNotList', { value: shown(views), views: KIOSK_VIEWS.join(', ') }));
    } else {
      const unknown = views.filter((v) => !(KIOSK_VIEWS as readonly unknown[]).includes(v));
      if (unknown.length > 0) problems.push(problem('problem.viewUnknown', { value: unknown.map(shown).join(', '), views: KIOSK_VIEWS.join(', ') }));
      const known = KIOSK_VIEWS.filter((v) => views.includes(v));
      if (known.length > 0) config.views = known;
    }
  }
  if (file.protocol !== undefined && file.protocol !== null) {
    if (typeof file.protocol === 'string' && PROTOCOL_PATH.test(file.protocol)) config.protocol = file.protocol;
    else problems.push(problem('problem.protocol', { value: shown(file.protocol) }));
  }
  return { config, problems };
}

/** `?kiosk` in the page's address turns kiosk mode on over the file (never off: a kiosk set up
 * by its file stays one whatever its address says). */
export function kioskInAddress(search: string): boolean {
  return new URLSearchParams(search).has('kiosk');
}
