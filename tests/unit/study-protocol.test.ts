/** A protocol decides what every participant of a study sees, so a wrong one must be refused
 * before anyone sits down, with the field and the fault named; the published examples and the
 * JSON Schema for editors must agree with the validator. */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import {
  ADJUSTMENT_FIELDS, CONSTANT_FIELDS, DEFAULT_DIAL_RANGE_PCT, FORCED_CHOICE_FIELDS, MAX_PROTOCOL_BYTES,
  parseProtocol, plannedTrials, PROTOCOL_FIELDS, PROTOCOL_SCHEMA, protocolSha256, STAIRCASE_FIELDS,
  type Protocol, type ProtocolError,
} from '../../src/study/protocol';

const protocolsDir = new URL('../../public/protocols/', import.meta.url);
const readProtocolFile = (name: string): string => readFileSync(new URL(name, protocolsDir), 'utf8');
const EXAMPLES = ['adjustment.json', 'constant-stimuli.json', 'staircase.json'];

const adjustment = (over: object = {}): object => ({
  kind: 'adjustment', identity: 'own', view: 'front', instruction: 'Your body as it is now', repetitions: 4,
  startOffsetPct: { min: 10, max: 30, sides: 'both' }, ...over,
});
const constant = (over: object = {}): object => ({ method: 'constant', levelsPct: [-10, 0, 10], repetitions: 5, seed: 7, ...over });
const staircase = (over: object = {}): object => ({
  method: 'staircase', rule: { down: 2, up: 1 }, startPct: 20, stepsPct: [8, 4, 2], stop: { reversals: 10 },
  boundsPct: { min: -40, max: 40 }, ...over,
});
const forcedChoice = (over: object = {}): object => ({
  kind: 'forced-choice', identity: 'own', view: 'side', display: 'single',
  question: 'Is this body thinner or heavier than you?', stimuli: constant(), ...over,
});
/** Block 0 an adjustment, block 1 a forced choice, so paths show which block is at fault. */
const protocolText = (over: { top?: object; first?: object; second?: object } = {}): string => JSON.stringify({
  schema: PROTOCOL_SCHEMA, id: 'test-protocol', title: 'Test', blocks: [over.first ?? adjustment(), over.second ?? forcedChoice()],
  ...over.top,
});

function parsed(text: string): Protocol {
  const result = parseProtocol(text);
  if (!result.ok) throw new Error(`expected a protocol, got ${JSON.stringify(result.errors)}`);
  return result.protocol;
}
function errorsOf(text: string): ProtocolError[] {
  const result = parseProtocol(text);
  if (result.ok) throw new Error('expected errors, got a protocol');
  return result.errors;
}

describe('the example protocols', () => {
  it.each(EXAMPLES)('%s is a valid protocol', (name) => {
    const protocol = parsed(readProtocolFile(name));
    expect(protocol.schema).toBe(PROTOCOL_SCHEMA);
    expect(protocol.blocks.length).toBeGreaterThan(0);
  });

  it('cover adjustment, constant stimuli and staircase, single and pair displays', () => {
    const blocks = EXAMPLES.flatMap((name) => parsed(readProtocolFile(name)).blocks);
    expect(new Set(blocks.map((b) => b.kind))).toEqual(new Set(['adjustment', 'forced-choice']));
    const forced = blocks.flatMap((b) => (b.kind === 'forced-choice' ? [b] : []));
    expect(new Set(forced.map((b) => b.stimuli.method))).toEqual(new Set(['constant', 'staircase']));
    expect(new Set(forced.map((b) => b.display))).toEqual(new Set(['single', 'pair']));
  });

  it('plan the trials they say in their descriptions', () => {
    const [adjust, constantStimuli, stair] = EXAMPLES.map((name) => parsed(readProtocolFile(name)));
    expect(adjust.blocks.map(plannedTrials)).toEqual([6, 6, 4]);
    expect(constantStimuli.blocks.map(plannedTrials)).toEqual([90, 36]);
    expect(stair.blocks.map(plannedTrials)).toEqual([null]);
  });
});

describe('parseProtocol', () => {
  it('fills the defaults a protocol may leave out', () => {
    const protocol = parsed(protocolText({ first: adjustment({ startOffsetPct: { min: 5, max: 20 } }) }));
    const block = protocol.blocks[0];
    expect(block.kind).toBe('adjustment');
    if (block.kind !== 'adjustment') return;
    expect(block.dialRangePct).toEqual(DEFAULT_DIAL_RANGE_PCT);
    expect(block.startOffsetPct).toEqual({ min: 5, max: 20, sides: 'both' });
    expect('timeLimitS' in block).toBe(false);
  });

  it('keeps every value it was given', () => {
    const protocol = parsed(protocolText({
      top: { description: 'A pilot' },
      second: forcedChoice({ display: 'pair', stimuli: staircase({ stop: { trials: 40 } }), responseTimeLimitS: 6, breakAfterTrials: 20 }),
    }));
    expect(protocol.description).toBe('A pilot');
    expect(protocol.blocks[1]).toEqual(forcedChoice({ display: 'pair', stimuli: staircase({ stop: { trials: 40 } }), responseTimeLimitS: 6, breakAfterTrials: 20 }));
    expect(plannedTrials(protocol.blocks[1])).toBe(40);
  });

  it('reads a file saved with a byte-order mark', () => {
    expect(parseProtocol(`\uFEFF${protocolText()}`).ok).toBe(true);
  });

  const huge = protocolText({ top: { description: 'x'.repeat(MAX_PROTOCOL_BYTES) } });
  // Each case breaks one thing and must be refused with exactly that field named.
  const broken: [string, string, string, RegExp][] = [
    ['text that is not JSON', '{"schema": "tailorme-protocol/1",', '', /not valid JSON/],
    ['a list instead of a protocol', '[]', '', /must be a protocol/],
    ['a file over the size limit', huge, '', /at most 256 KB/],
    ['a newer schema version', protocolText({ top: { schema: 'tailorme-protocol/2' } }), 'schema', /must be "tailorme-protocol\/1".*got "tailorme-protocol\/2"/],
    ['a misspelt top-level field', protocolText({ top: { titel: 'x' } }), 'titel', /not a field of a protocol; did you mean "title"/],
    ['an id with spaces', protocolText({ top: { id: 'my study' } }), 'id', /letters, digits/],
    ['no blocks', protocolText({ top: { blocks: [] } }), 'blocks', /at least one/],
    ['an unknown block kind', protocolText({ first: adjustment({ kind: 'adjust' }) }), 'blocks[0].kind', /one of "adjustment", "forced-choice"/],
    ['a misspelt block field', protocolText({ first: adjustment({ repetitons: 3 }) }), 'blocks[0].repetitons', /did you mean "repetitions"/],
    ['zero repetitions', protocolText({ first: adjustment({ repetitions: 0 }) }), 'blocks[0].repetitions', /whole number of repetitions from 1 to 100, got 0/],
    ['a fractional repetition count', protocolText({ first: adjustment({ repetitions: 2.5 }) }), 'blocks[0].repetitions', /got 2.5/],
    ['an unknown identity', protocolText({ first: adjustment({ identity: 'self' }) }), 'blocks[0].identity', /"own", "other"/],
    ['an unknown view', protocolText({ first: adjustment({ view: 'back' }) }), 'blocks[0].view', /"front", "side", "turntable"/],
    ['a block without its instruction', protocolText({ first: adjustment({ instruction: undefined }) }), 'blocks[0].instruction', /^is missing; it must be the instruction/],
    ['an empty instruction', protocolText({ first: adjustment({ instruction: ' ' }) }), 'blocks[0].instruction', /non-empty text/],
    ['a negative time limit', protocolText({ first: adjustment({ timeLimitS: -5 }) }), 'blocks[0].timeLimitS', /seconds above 0.*got -5/],
    ['start offsets with min above max', protocolText({ first: adjustment({ startOffsetPct: { min: 30, max: 10 } }) }), 'blocks[0].startOffsetPct', /min must not exceed max/],
    ['a start offset beyond the dial', protocolText({ first: adjustment({ startOffsetPct: { min: 10, max: 40 } }) }), 'blocks[0].startOffsetPct.max', /within the dial/],
    ['a negative offset size', protocolText({ first: adjustment({ startOffsetPct: { min: -10, max: 20 } }) }), 'blocks[0].startOffsetPct.min', /from 0 to 50, got -10/],
    ['a dial without the true body', protocolText({ first: adjustment({ dialRangePct: { min: 5, max: 30 } }) }), 'blocks[0].dialRangePct', /include the true body/],
    ['a zero break interval', protocolText({ first: adjustment({ breakAfterTrials: 0 }) }), 'blocks[0].breakAfterTrials', /from 1 to 1000/],
    ['an unknown display', protocolText({ second: forcedChoice({ display: 'triple' }) }), 'blocks[1].display', /"single", "pair"/],
    ['an unknown stimulus method', protocolText({ second: forcedChoice({ stimuli: constant({ method: 'adaptive' }) }) }), 'blocks[1].stimuli.method', /"constant", "staircase"/],
    ['an empty level list', protocolText({ second: forcedChoice({ stimuli: constant({ levelsPct: [] }) }) }), 'blocks[1].stimuli.levelsPct', /at least one/],
    ['a level given as text', protocolText({ second: forcedChoice({ stimuli: constant({ levelsPct: [5, '10'] }) }) }), 'blocks[1].stimuli.levelsPct[1]', /number of % BMI.*got "10"/],
    ['a level beyond 50 %', protocolText({ second: forcedChoice({ stimuli: constant({ levelsPct: [-10, 60] }) }) }), 'blocks[1].stimuli.levelsPct[1]', /from -50 to 50, got 60/],
    ['an infinite level', protocolText({ second: forcedChoice({ stimuli: constant() }) }).replace('[-10,0,10]', '[-10,1e400]'), 'blocks[1].stimuli.levelsPct[1]', /got Infinity/],
    ['a repeated level', protocolText({ second: forcedChoice({ stimuli: constant({ levelsPct: [5, 10, 5] }) }) }), 'blocks[1].stimuli.levelsPct[2]', /repeats the level 5/],
    ['the true body as a pair level', protocolText({ second: forcedChoice({ display: 'pair' }) }), 'blocks[1].stimuli.levelsPct[1]', /pair display/],
    ['a negative seed', protocolText({ second: forcedChoice({ stimuli: constant({ seed: -1 }) }) }), 'blocks[1].stimuli.seed', /got -1/],
    ['a constant-stimuli field in a staircase', protocolText({ second: forcedChoice({ stimuli: staircase({ levelsPct: [1] }) }) }), 'blocks[1].stimuli.levelsPct', /not a field of a staircase/],
    ['a negative step', protocolText({ second: forcedChoice({ stimuli: staircase({ stepsPct: [8, 4, -4] }) }) }), 'blocks[1].stimuli.stepsPct[2]', /must be a positive number of % BMI up to 50, got -4/],
    ['steps that do not shrink', protocolText({ second: forcedChoice({ stimuli: staircase({ stepsPct: [8, 8] }) }) }), 'blocks[1].stimuli.stepsPct[1]', /smaller than the step before it \(8\), got 8/],
    ['a start outside the bounds', protocolText({ second: forcedChoice({ stimuli: staircase({ startPct: 45 }) }) }), 'blocks[1].stimuli.startPct', /inside boundsPct \(-40 to 40\), got 45/],
    ['bounds with min above max', protocolText({ second: forcedChoice({ stimuli: staircase({ boundsPct: { min: 30, max: -30 } }) }) }), 'blocks[1].stimuli.boundsPct', /min must be below max/],
    ['a rule of zero answers', protocolText({ second: forcedChoice({ stimuli: staircase({ rule: { down: 0, up: 1 } }) }) }), 'blocks[1].stimuli.rule.down', /from 1 to 3, got 0/],
    ['a rule other than k-down-1-up', protocolText({ second: forcedChoice({ stimuli: staircase({ rule: { down: 2, up: 2 } }) }) }), 'blocks[1].stimuli.rule.up', /must be 1 .*got 2/],
    ['one reversal to stop on', protocolText({ second: forcedChoice({ stimuli: staircase({ stop: { reversals: 1 } }) }) }), 'blocks[1].stimuli.stop.reversals', /from 2 to 100, got 1/],
    ['two stop rules at once', protocolText({ second: forcedChoice({ stimuli: staircase({ stop: { reversals: 8, trials: 40 } }) }) }), 'blocks[1].stimuli.stop', /exactly one.*got both/],
  ];

  it.each(broken)('refuses %s, naming the field', (_case, text, path, message) => {
    const errors = errorsOf(text);
    expect(errors.map((e) => e.path)).toEqual([path]);
    expect(errors[0].message).toMatch(message);
  });

  it('reports every fault of a file at once', () => {
    const errors = errorsOf(protocolText({
      first: adjustment({ repetitions: 0, view: 'back' }),
      second: forcedChoice({ stimuli: staircase({ stepsPct: [4, 8] }) }),
    }));
    expect(errors.map((e) => e.path)).toEqual(['blocks[0].view', 'blocks[0].repetitions', 'blocks[1].stimuli.stepsPct[1]']);
  });

  it('says what is wrong in a sentence that shows the value given', () => {
    const [error] = errorsOf(protocolText({ second: forcedChoice({ stimuli: staircase({ stepsPct: [8, 4, -4] }) }) }));
    expect(error).toEqual({ path: 'blocks[1].stimuli.stepsPct[2]', message: 'must be a positive number of % BMI up to 50, got -4' });
  });
});

describe('protocolSha256', () => {
  it('is the SHA-256 of the exact text, in lowercase hex', async () => {
    expect(await protocolSha256('abc')).toBe('ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad');
  });
});

describe('protocol.schema.json', () => {
  type SchemaNode = { properties?: Record<string, unknown>; required?: string[]; additionalProperties?: boolean };
  const schema = JSON.parse(readProtocolFile('protocol.schema.json')) as SchemaNode & {
    $schema: string; $defs: Record<string, SchemaNode>;
  };
  const fields = (node: SchemaNode): string[] => Object.keys(node.properties ?? {}).sort();

  it('is a draft 2020-12 schema of the same format tag', () => {
    expect(schema.$schema).toBe('https://json-schema.org/draft/2020-12/schema');
    expect(schema.properties?.schema).toEqual({ const: PROTOCOL_SCHEMA });
  });

  it.each([
    ['the protocol', schema, PROTOCOL_FIELDS],
    ['an adjustment block', schema.$defs.adjustmentBlock, ADJUSTMENT_FIELDS],
    ['a forced-choice block', schema.$defs.forcedChoiceBlock, FORCED_CHOICE_FIELDS],
    ['constant stimuli', schema.$defs.constantStimuli, CONSTANT_FIELDS],
    ['a staircase', schema.$defs.staircaseStimuli, STAIRCASE_FIELDS],
  ] as const)('names the same fields as the validator for %s, and no others', (_what, node, known) => {
    expect(fields(node)).toEqual([...known].sort());
    expect(node.additionalProperties).toBe(false);
  });

  it.each([
    ['adjustmentBlock', adjustment(), 'first', 'blocks[0]'],
    ['forcedChoiceBlock', forcedChoice(), 'second', 'blocks[1]'],
  ] as const)('requires what the validator requires in a %s', (def, block, slot, path) => {
    const required = schema.$defs[def].required ?? [];
    expect(required.length).toBeGreaterThan(0);
    for (const field of required) {
      const without: Record<string, unknown> = { ...block };
      delete without[field];
      expect(errorsOf(protocolText({ [slot]: without })).map((e) => e.path)).toContain(`${path}.${field}`);
    }
    for (const field of Object.keys(block).filter((f) => !required.includes(f))) {
      const without: Record<string, unknown> = { ...block };
      delete without[field];
      expect(parseProtocol(protocolText({ [slot]: without })).ok).toBe(true);
    }
  });
});
