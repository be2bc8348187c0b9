/** Study protocols: the JSON a study team writes to say which trials a participant sees.
 *
 * A protocol is read once, before a participant sits down, so every mistake in it is reported
 * at once, each naming its field by a JSON path (`blocks[1].stimuli.stepsPct[2]`) in a sentence a
 * clinician can act on. Unknown fields are errors: a misspelt `repetitons` must not silently fall
 * back to a default and change the study. All body changes are in percent of the participant's
 * own BMI, positive heavier, negative thinner. public/protocols/protocol.schema.json describes
 * the same format for editors; this validator is the authority. */

/** The format tag; a file with any other value is refused rather than half understood. */
export const PROTOCOL_SCHEMA = 'tailorme-protocol/1';
/** Protocols are small hand-written files; anything larger is a wrong file, not a protocol. */
export const MAX_PROTOCOL_BYTES = 256 * 1024;
/** The largest body change, in % BMI, any field may ask for: beyond it the model leaves the
 * range of bodies it was trained on. */
export const PCT_LIMIT = 50;
/** The dial of an adjustment block when the protocol names none. */
export const DEFAULT_DIAL_RANGE_PCT: PctRange = { min: -30, max: 30 };

export const REPETITIONS_RANGE = { min: 1, max: 100 } as const;
export const REVERSALS_RANGE = { min: 2, max: 100 } as const;
export const STOP_TRIALS_RANGE = { min: 1, max: 500 } as const;
export const RULE_DOWN_RANGE = { min: 1, max: 3 } as const;
export const TIME_LIMIT_MAX_S = 600;
export const BREAK_AFTER_RANGE = { min: 1, max: 1000 } as const;
export const MAX_BLOCKS = 100;
export const MAX_LEVELS = 100;
export const MAX_STEPS = 10;
export const MAX_TEXT_CHARS = 500;
export const SEED_MAX = 2 ** 32 - 1;

/** Whose body is shown: the participant's own, or another identity of matched stature and BMI
 * (the control condition of body-image studies). */
export type Identity = 'own' | 'other';
export type View = 'front' | 'side' | 'turntable';
/** Where start offsets of an adjustment lie relative to the true body. */
export type OffsetSides = 'both' | 'above' | 'below';
/** `single`: one body, "thinner or heavier than you?"; `pair`: the true and an altered body side
 * by side, "which one is you?". */
export type ForcedChoiceDisplay = 'single' | 'pair';

export interface PctRange {
  min: number;
  max: number;
}

/** Magnitudes (≥ 0) of the dial's start offset, drawn per trial; `sides` says whether it starts
 * heavier, thinner or either. */
export interface StartOffsetRange extends PctRange {
  sides: OffsetSides;
}

/** What every block varies besides its task. */
export interface BlockConditions {
  identity: Identity;
  view: View;
  /** A rest screen after every this many trials; none when absent. */
  breakAfterTrials?: number;
}

/** Method of adjustment: the participant turns a BMI dial until the body matches `instruction`. */
export interface AdjustmentBlock extends BlockConditions {
  kind: 'adjustment';
  instruction: string;
  repetitions: number;
  startOffsetPct: StartOffsetRange;
  dialRangePct: PctRange;
  timeLimitS?: number;
}

/** Method of constant stimuli: every level `repetitions` times, shuffled by `seed` so a session
 * can be reproduced. */
export interface ConstantStimuli {
  method: 'constant';
  levelsPct: number[];
  repetitions: number;
  seed: number;
}

/** k-down-1-up: `down` answers of "heavier" in a row step the level down, one "thinner" steps
 * it up, so the track settles where P("heavier") is 50, 70.7 or 79.4 % for k = 1, 2, 3. `up`
 * is written out so a protocol reads as the rule's usual name, and must be 1. */
export interface StaircaseRule {
  down: 1 | 2 | 3;
  up: 1;
}

export type StaircaseStop = { reversals: number } | { trials: number };

/** An adaptive staircase: steps shrink through `stepsPct` at each reversal, the level is held
 * inside `boundsPct`. */
export interface StaircaseStimuli {
  method: 'staircase';
  rule: StaircaseRule;
  startPct: number;
  stepsPct: number[];
  stop: StaircaseStop;
  boundsPct: PctRange;
}

export type Stimuli = ConstantStimuli | StaircaseStimuli;

export interface ForcedChoiceBlock extends BlockConditions {
  kind: 'forced-choice';
  display: ForcedChoiceDisplay;
  question: string;
  stimuli: Stimuli;
  responseTimeLimitS?: number;
}

export type Block = AdjustmentBlock | ForcedChoiceBlock;
export type BlockKind = Block['kind'];

export interface Protocol {
  schema: typeof PROTOCOL_SCHEMA;
  id: string;
  title: string;
  description?: string;
  blocks: Block[];
}

/** One thing wrong with a protocol. `path` is empty when the file as a whole is wrong. */
export interface ProtocolError {
  path: string;
  message: string;
}

export type ProtocolResult = { ok: true; protocol: Protocol } | { ok: false; errors: ProtocolError[] };

export const PROTOCOL_FIELDS = ['schema', 'id', 'title', 'description', 'blocks'] as const;
export const CONDITION_FIELDS = ['kind', 'identity', 'view', 'breakAfterTrials'] as const;
export const ADJUSTMENT_FIELDS = [
  ...CONDITION_FIELDS, 'instruction', 'repetitions', 'startOffsetPct', 'dialRangePct', 'timeLimitS',
] as const;
export const FORCED_CHOICE_FIELDS = [
  ...CONDITION_FIELDS, 'display', 'question', 'stimuli', 'responseTimeLimitS',
] as const;
export const CONSTANT_FIELDS = ['method', 'levelsPct', 'repetitions', 'seed'] as const;
export const STAIRCASE_FIELDS = ['method', 'rule', 'startPct', 'stepsPct', 'stop', 'boundsPct'] as const;

const BLOCK_KINDS: readonly BlockKind[] = ['adjustment', 'forced-choice'];
const IDENTITIES: readonly Identity[] = ['own', 'other'];
const VIEWS: readonly View[] = ['front', 'side', 'turntable'];
const SIDES: readonly OffsetSides[] = ['both', 'above', 'below'];
const DISPLAYS: readonly ForcedChoiceDisplay[] = ['single', 'pair'];
const METHODS: readonly Stimuli['method'][] = ['constant', 'staircase'];
/** Ids end up in file names and CSV cells, so they stay plain. */
const ID_PATTERN = /^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$/;

type JsonObject = Record<string, unknown>;

function isObject(value: unknown): value is JsonObject {
  return typeof value === 'object' && value !== null && !Array.isArray(value);
}

/** The offending value as the clinician wrote it, short enough for one line. */
function shown(value: unknown): string {
  if (value === undefined) return 'nothing';
  if (Array.isArray(value)) return value.length === 0 ? 'an empty list' : `a list of ${value.length}`;
  if (isObject(value)) return 'an object';
  // JSON.parse reads 1e400 as Infinity, which JSON.stringify would show as null.
  if (typeof value === 'number') return String(value);
  const text = JSON.stringify(value);
  return text.length > 60 ? `${text.slice(0, 57)}...` : text;
}

const child = (path: string, key: string): string => (path ? `${path}.${key}` : key);
const item = (path: string, index: number): string => `${path}[${index}]`;

/** Edit distance, to turn an unknown field into "did you mean …". */
function editDistance(a: string, b: string): number {
  let previous = Array.from({ length: b.length + 1 }, (_, j) => j);
  for (let i = 1; i <= a.length; i++) {
    const current = [i];
    for (let j = 1; j <= b.length; j++) {
      const substitution = previous[j - 1] + (a[i - 1].toLowerCase() === b[j - 1].toLowerCase() ? 0 : 1);
      current.push(Math.min(previous[j] + 1, current[j - 1] + 1, substitution));
    }
    previous = current;
  }
  return previous[b.length];
}

/** Collects every error of one protocol, so a study team fixes a file in one pass. */
class Checker {
  readonly errors: ProtocolError[] = [];

  fail(path: string, message: string): undefined {
    this.errors.push({ path, message });
    return undefined;
  }

  /** A value that is not what `expected` says; a missing one is said to be missing. */
  bad(path: string, value: unknown, expected: string): undefined {
    return this.fail(path, value === undefined ? `is missing; it must be ${expected}` : `must be ${expected}, got ${shown(value)}`);
  }

  /** An object whose fields are all in `known`; each stranger is an error. */
  object(path: string, value: unknown, what: string, known: readonly string[]): JsonObject | undefined {
    if (!isObject(value)) return this.bad(path, value, `${what} (an object in braces)`);
    for (const key of Object.keys(value)) {
      if (known.includes(key)) continue;
      const [nearest] = known.map((k) => ({ k, d: editDistance(k, key) })).sort((a, b) => a.d - b.d);
      const hint = nearest && nearest.d <= 2 ? `; did you mean "${nearest.k}"?` : `; known fields are ${known.join(', ')}`;
      this.fail(child(path, key), `is not a field of ${what}${hint}`);
    }
    return value;
  }

  text(path: string, value: unknown, what: string, optional = false): string | undefined {
    if (value === undefined && optional) return undefined;
    if (typeof value !== 'string' || value.trim() === '') {
      return this.bad(path, value, `${what} (non-empty text)`);
    }
    if (value.length > MAX_TEXT_CHARS) {
      return this.fail(path, `must be at most ${MAX_TEXT_CHARS} characters, got ${value.length}`);
    }
    return value;
  }

  choice<T extends string>(path: string, value: unknown, options: readonly T[]): T | undefined {
    if (typeof value === 'string' && (options as readonly string[]).includes(value)) return value as T;
    return this.bad(path, value, `one of ${options.map((o) => `"${o}"`).join(', ')}`);
  }

  integer(path: string, value: unknown, range: { min: number; max: number }, what: string): number | undefined {
    if (typeof value !== 'number' || !Number.isInteger(value) || value < range.min || value > range.max) {
      return this.bad(path, value, `a whole number of ${what} from ${range.min} to ${range.max}`);
    }
    return value;
  }

  /** A body change in % BMI, heavier or thinner, within the model's range. */
  pct(path: string, value: unknown): number | undefined {
    if (typeof value !== 'number' || !Number.isFinite(value) || Math.abs(value) > PCT_LIMIT) {
      return this.bad(path, value, `a number of % BMI from -${PCT_LIMIT} to ${PCT_LIMIT}`);
    }
    return value;
  }

  /** A size of change in % BMI: above zero (or at zero where `zeroAllowed`) and within range. */
  magnitude(path: string, value: unknown, zeroAllowed: boolean): number | undefined {
    const ok = typeof value === 'number' && Number.isFinite(value) && value <= PCT_LIMIT
      && (zeroAllowed ? value >= 0 : value > 0);
    if (!ok) {
      const kind = zeroAllowed ? 'a number of % BMI from 0' : 'a positive number of % BMI up';
      return this.bad(path, value, `${kind} to ${PCT_LIMIT}`);
    }
    return value as number;
  }

  seconds(path: string, value: unknown): number | undefined {
    if (value === undefined) return undefined;
    if (typeof value !== 'number' || !Number.isFinite(value) || value <= 0 || value > TIME_LIMIT_MAX_S) {
      return this.bad(path, value, `a number of seconds above 0 and at most ${TIME_LIMIT_MAX_S}`);
    }
    return value;
  }

  list(path: string, value: unknown, what: string, maxLength: number): unknown[] | undefined {
    if (!Array.isArray(value)) return this.bad(path, value, `a list of ${what} in brackets`);
    if (value.length === 0) return this.fail(path, `must list at least one of ${what}, got an empty list`);
    if (value.length > maxLength) return this.fail(path, `must list at most ${maxLength} ${what}, got ${value.length}`);
    return value;
  }

  /** A {min, max} pair in % BMI with min below max. */
  range(path: string, value: unknown, what: string): PctRange | undefined {
    const range = this.object(path, value, what, ['min', 'max']);
    if (!range) return undefined;
    const min = this.pct(child(path, 'min'), range.min);
    const max = this.pct(child(path, 'max'), range.max);
    if (min === undefined || max === undefined) return undefined;
    if (min >= max) return this.fail(path, `min must be below max, got min ${min} and max ${max}`);
    return { min, max };
  }
}

function conditions(c: Checker, path: string, raw: JsonObject): BlockConditions | undefined {
  const identity = c.choice(child(path, 'identity'), raw.identity, IDENTITIES);
  const view = c.choice(child(path, 'view'), raw.view, VIEWS);
  const breakAfterTrials = raw.breakAfterTrials === undefined ? undefined
    : c.integer(child(path, 'breakAfterTrials'), raw.breakAfterTrials, BREAK_AFTER_RANGE, 'trials');
  if (identity === undefined || view === undefined) return undefined;
  if (raw.breakAfterTrials !== undefined && breakAfterTrials === undefined) return undefined;
  return { identity, view, ...(breakAfterTrials === undefined ? {} : { breakAfterTrials }) };
}

function startOffset(c: Checker, path: string, value: unknown, dial: PctRange | undefined): StartOffsetRange | undefined {
  const raw = c.object(path, value, 'a start offset range', ['min', 'max', 'sides']);
  if (!raw) return undefined;
  const min = c.magnitude(child(path, 'min'), raw.min, true);
  const max = c.magnitude(child(path, 'max'), raw.max, true);
  const sides = raw.sides === undefined ? 'both' : c.choice(child(path, 'sides'), raw.sides, SIDES);
  if (min === undefined || max === undefined || sides === undefined) return undefined;
  if (min > max) return c.fail(path, `min must not exceed max (both are sizes of the offset), got min ${min} and max ${max}`);
  if (dial) {
    // A start the dial cannot show would put the participant on a body they can never leave.
    if (sides !== 'below' && max > dial.max) {
      return c.fail(child(path, 'max'), `must lie within the dial (up to +${dial.max} % BMI), got ${max}`);
    }
    if (sides !== 'above' && max > -dial.min) {
      return c.fail(child(path, 'max'), `must lie within the dial (down to ${dial.min} % BMI), got ${max}`);
    }
  }
  return { min, max, sides };
}

function adjustment(c: Checker, path: string, value: unknown): AdjustmentBlock | undefined {
  const raw = c.object(path, value, 'an adjustment block', ADJUSTMENT_FIELDS);
  if (!raw) return undefined;
  const shared = conditions(c, path, raw);
  const instruction = c.text(child(path, 'instruction'), raw.instruction, 'the instruction shown to the participant');
  const repetitions = c.integer(child(path, 'repetitions'), raw.repetitions, REPETITIONS_RANGE, 'repetitions');
  let dialRangePct: PctRange | undefined = DEFAULT_DIAL_RANGE_PCT;
  if (raw.dialRangePct !== undefined) {
    const dialPath = child(path, 'dialRangePct');
    dialRangePct = c.range(dialPath, raw.dialRangePct, 'the dial range');
    if (dialRangePct && (dialRangePct.min >= 0 || dialRangePct.max <= 0)) {
      dialRangePct = c.fail(dialPath, `must include the true body (min below 0, max above 0), got ${dialRangePct.min} to ${dialRangePct.max}`);
    }
  }
  const startOffsetPct = startOffset(c, child(path, 'startOffsetPct'), raw.startOffsetPct, dialRangePct);
  const timeLimitS = c.seconds(child(path, 'timeLimitS'), raw.timeLimitS);
  if (!shared || instruction === undefined || repetitions === undefined || !dialRangePct || !startOffsetPct) return undefined;
  if (raw.timeLimitS !== undefined && timeLimitS === undefined) return undefined;
  return {
    kind: 'adjustment', ...shared, instruction, repetitions, startOffsetPct, dialRangePct,
    ...(timeLimitS === undefined ? {} : { timeLimitS }),
  };
}

function constantStimuli(c: Checker, path: string, raw: JsonObject, display: ForcedChoiceDisplay | undefined): ConstantStimuli | undefined {
  const levelsPath = child(path, 'levelsPct');
  const list = c.list(levelsPath, raw.levelsPct, 'levels in % BMI', MAX_LEVELS);
  const levels = list?.map((level, i) => c.pct(item(levelsPath, i), level));
  const repetitions = c.integer(child(path, 'repetitions'), raw.repetitions, REPETITIONS_RANGE, 'repetitions');
  const seed = c.integer(child(path, 'seed'), raw.seed, { min: 0, max: SEED_MAX }, 'seed');
  if (!levels || levels.some((l) => l === undefined) || repetitions === undefined || seed === undefined) return undefined;
  const levelsPct = levels as number[];
  let ok = true;
  levelsPct.forEach((level, i) => {
    if (levelsPct.indexOf(level) !== i) {
      c.fail(item(levelsPath, i), `repeats the level ${level}; list each level once and set repetitions instead`);
      ok = false;
    } else if (display === 'pair' && level === 0) {
      // Two identical bodies side by side cannot be told apart, so the answer would be a coin flip.
      c.fail(item(levelsPath, i), 'must not be 0 in a pair display: both bodies would be the true body');
      ok = false;
    }
  });
  return ok ? { method: 'constant', levelsPct, repetitions, seed } : undefined;
}

function staircaseStimuli(c: Checker, path: string, raw: JsonObject): StaircaseStimuli | undefined {
  const rulePath = child(path, 'rule');
  const ruleRaw = c.object(rulePath, raw.rule, 'a staircase rule', ['down', 'up']);
  const down = ruleRaw && c.integer(child(rulePath, 'down'), ruleRaw.down, RULE_DOWN_RANGE, 'answers in a row');
  if (ruleRaw && ruleRaw.up !== 1) c.bad(child(rulePath, 'up'), ruleRaw.up, '1 (only k-down-1-up staircases are run)');
  const up = ruleRaw?.up === 1 ? 1 : undefined;
  const boundsPct = c.range(child(path, 'boundsPct'), raw.boundsPct, 'the staircase bounds');
  let startPct = c.pct(child(path, 'startPct'), raw.startPct);
  if (startPct !== undefined && boundsPct && (startPct < boundsPct.min || startPct > boundsPct.max)) {
    startPct = c.fail(child(path, 'startPct'), `must lie inside boundsPct (${boundsPct.min} to ${boundsPct.max}), got ${startPct}`);
  }

  const stepsPath = child(path, 'stepsPct');
  const stepList = c.list(stepsPath, raw.stepsPct, 'step sizes in % BMI', MAX_STEPS);
  const steps = stepList?.map((step, i) => c.magnitude(item(stepsPath, i), step, false));
  let stepsPct: number[] | undefined;
  if (steps && steps.every((s) => s !== undefined)) {
    stepsPct = steps as number[];
    for (let i = 1; i < stepsPct.length; i++) {
      if (stepsPct[i] >= stepsPct[i - 1]) {
        stepsPct = c.fail(item(stepsPath, i), `must be smaller than the step before it (${steps[i - 1]}), got ${steps[i]}; steps shrink at each reversal`);
        break;
      }
    }
    if (stepsPct && boundsPct && stepsPct[0] > boundsPct.max - boundsPct.min) {
      stepsPct = c.fail(item(stepsPath, 0), `must not exceed the width of boundsPct (${boundsPct.max - boundsPct.min}), got ${stepsPct[0]}`);
    }
  }

  const stopPath = child(path, 'stop');
  const stopRaw = c.object(stopPath, raw.stop, 'a stop rule', ['reversals', 'trials']);
  let stop: StaircaseStop | undefined;
  if (stopRaw) {
    const hasReversals = stopRaw.reversals !== undefined;
    const hasTrials = stopRaw.trials !== undefined;
    if (hasReversals === hasTrials) {
      c.fail(stopPath, `must give exactly one of "reversals" or "trials", got ${hasReversals ? 'both' : 'neither'}`);
    } else if (hasReversals) {
      const reversals = c.integer(child(stopPath, 'reversals'), stopRaw.reversals, REVERSALS_RANGE, 'reversals');
      stop = reversals === undefined ? undefined : { reversals };
    } else {
      const trials = c.integer(child(stopPath, 'trials'), stopRaw.trials, STOP_TRIALS_RANGE, 'trials');
      stop = trials === undefined ? undefined : { trials };
    }
  }
  if (down === undefined || up === undefined || !boundsPct || startPct === undefined || !stepsPct || !stop) return undefined;
  return { method: 'staircase', rule: { down: down as StaircaseRule['down'], up }, startPct, stepsPct, stop, boundsPct };
}

function forcedChoice(c: Checker, path: string, value: unknown): ForcedChoiceBlock | undefined {
  const raw = c.object(path, value, 'a forced-choice block', FORCED_CHOICE_FIELDS);
  if (!raw) return undefined;
  const shared = conditions(c, path, raw);
  const display = c.choice(child(path, 'display'), raw.display, DISPLAYS);
  const question = c.text(child(path, 'question'), raw.question, 'the question shown to the participant');
  const stimuliPath = child(path, 'stimuli');
  let stimuli: Stimuli | undefined;
  if (!isObject(raw.stimuli)) {
    c.bad(stimuliPath, raw.stimuli, `the stimuli (an object in braces)`);
  } else {
    const method = c.choice(child(stimuliPath, 'method'), raw.stimuli.method, METHODS);
    if (method === 'constant') {
      const rawStimuli = c.object(stimuliPath, raw.stimuli, 'constant stimuli', CONSTANT_FIELDS);
      stimuli = rawStimuli && constantStimuli(c, stimuliPath, rawStimuli, display);
    } else if (method === 'staircase') {
      const rawStimuli = c.object(stimuliPath, raw.stimuli, 'a staircase', STAIRCASE_FIELDS);
      stimuli = rawStimuli && staircaseStimuli(c, stimuliPath, rawStimuli);
    }
  }
  const responseTimeLimitS = c.seconds(child(path, 'responseTimeLimitS'), raw.responseTimeLimitS);
  if (!shared || display === undefined || question === undefined || !stimuli) return undefined;
  if (raw.responseTimeLimitS !== undefined && responseTimeLimitS === undefined) return undefined;
  return {
    kind: 'forced-choice', ...shared, display, question, stimuli,
    ...(responseTimeLimitS === undefined ? {} : { responseTimeLimitS }),
  };
}

function block(c: Checker, path: string, value: unknown): Block | undefined {
  if (!isObject(value)) return c.bad(path, value, `a block (an object in braces)`);
  const kind = c.choice(child(path, 'kind'), value.kind, BLOCK_KINDS);
  if (kind === 'adjustment') return adjustment(c, path, value);
  if (kind === 'forced-choice') return forcedChoice(c, path, value);
  return undefined;
}

/** Reads a protocol file's text. Either the protocol, with defaults filled in, or every error
 * found; never a protocol that is only partly right. */
export function parseProtocol(text: string): ProtocolResult {
  const c = new Checker();
  // Text length never exceeds the UTF-8 size, so a huge file is refused before encoding it.
  const bytes = text.length > MAX_PROTOCOL_BYTES ? text.length : new TextEncoder().encode(text).length;
  if (bytes > MAX_PROTOCOL_BYTES) {
    c.fail('', `is ${Math.round(bytes / 1024)} KB; a protocol must be at most ${MAX_PROTOCOL_BYTES / 1024} KB, so this is likely the wrong file`);
    return { ok: false, errors: c.errors };
  }
  let data: unknown;
  try {
    // Editors on Windows may save a byte-order mark, which JSON itself does not allow.
    data = JSON.parse(text.replace(/^\uFEFF/, ''));
  } catch (error) {
    const reason = error instanceof Error ? error.message : String(error);
    c.fail('', `is not valid JSON (${reason}); check for a missing comma, quote or bracket`);
    return { ok: false, errors: c.errors };
  }
  const raw = c.object('', data, 'a protocol', PROTOCOL_FIELDS);
  if (!raw) return { ok: false, errors: c.errors };
  if (raw.schema !== PROTOCOL_SCHEMA) {
    c.bad('schema', raw.schema, `"${PROTOCOL_SCHEMA}" (the format this app reads)`);
    return { ok: false, errors: c.errors };
  }
  let id: string | undefined;
  if (typeof raw.id !== 'string' || !ID_PATTERN.test(raw.id)) {
    c.bad('id', raw.id, `1 to 64 letters, digits, dots, dashes or underscores, starting with a letter or digit`);
  } else {
    id = raw.id;
  }
  const title = c.text('title', raw.title, 'the protocol title');
  const description = c.text('description', raw.description, 'a description', true);
  const list = c.list('blocks', raw.blocks, 'blocks', MAX_BLOCKS);
  const blocks = list?.map((b, i) => block(c, item('blocks', i), b));
  if (c.errors.length > 0 || id === undefined || title === undefined || !blocks) return { ok: false, errors: c.errors };
  return {
    ok: true,
    protocol: {
      schema: PROTOCOL_SCHEMA, id, title, ...(description === undefined ? {} : { description }), blocks: blocks as Block[],
    },
  };
}

/** Trials a block will run, where known in advance; a staircase stopping on reversals has no
 * fixed count, so it gives null. */
export function plannedTrials(b: Block): number | null {
  if (b.kind === 'adjustment') return b.repetitions;
  if (b.stimuli.method === 'constant') return b.stimuli.levelsPct.length * b.stimuli.repetitions;
  return 'trials' in b.stimuli.stop ? b.stimuli.stop.trials : null;
}

/** Lowercase hex SHA-256 of a protocol file's exact text, logged with every trial so results
 * can be tied to the very file that produced them. */
export async function protocolSha256(text: string): Promise<string> {
  const digest = await globalThis.crypto.subtle.digest('SHA-256', new TextEncoder().encode(text));
  return Array.from(new Uint8Array(digest), (b) => b.toString(16).padStart(2, '0')).join('');
}
