import { describe, expect, it } from 'vitest';
import { BodyStore } from '../../src/ui/bodyStore';
import { UndoHistory } from '../../src/ui/history';
import { encodeStateHash, readStateHash } from '../../src/ui/urlState';
import { candidateFromStateFile, parseStateFile, toStateFile } from '../../src/ui/stateFile';
import type { BodyState } from '../../src/ui/bodyState';
import type { LatentInfo } from '../../src/model/bundleTypes';
import { centimetersToCode, codeToCentimeters, sampleCode, seededUniform } from '../../src/model/latentSpace';
import { centimeters } from '../../src/geometry/units';

const latents: LatentInfo[] = Array.from({ length: 103 }, (_, i) => ({
  index: i, name: `latent_${i}`, group: i < 51 ? 'skeleton' : 'soft', kind: 'learned',
  mean: 0.01 * i, sigma: 1 + 0.001 * i, measurement: null,
}));
const meanCode = latents.map((l) => l.mean);
const initial: BodyState = { sex: 'female', code: meanCode, densityKgPerM3: 1010 };

describe('URL state', () => {
  it('round-trips sex, density and code', () => {
    const state: BodyState = { sex: 'male', code: meanCode.map((v, i) => v + Math.sin(i)), densityKgPerM3: 985 };
    const hash = encodeStateHash(state);
    const reading = readStateHash(hash);
    if (reading.kind !== 'state') throw new Error('expected a state');
    const decoded = reading.candidate;
    expect(decoded.sex).toBe('male');
    expect(decoded.densityKgPerM3).toBe(985);
    decoded.code.forEach((v, i) => expect(v).toBeCloseTo(state.code[i], 6));
    expect(encodeStateHash({ ...decoded, densityKgPerM3: 985 })).toBe(hash);
  });

  it('rejects hashes that describe no body', () => {
    expect(readStateHash('').kind).toBe('empty');
    expect(readStateHash('#sex=alien&z=AAAA').kind).toBe('broken');
  });
});

describe('undo history', () => {
  it('merges one drag into one step and redoes it', () => {
    const store = new BodyStore(initial);
    for (let k = 1; k <= 10; k++) store.setLatent(51, 0.1 * k, 'drag-51-1');
    store.endGesture();
    store.setLatent(51, 2, 'drag-51-2');
    expect(store.state.code[51]).toBe(2);
    store.undo();
    expect(store.state.code[51]).toBeCloseTo(1);
    store.undo();
    expect(store.state.code[51]).toBe(meanCode[51]);
    expect(store.canUndo).toBe(false);
    store.redo();
    expect(store.state.code[51]).toBeCloseTo(1);
  });

  it('does not merge edits without a key and drops redo after a new edit', () => {
    const history = new UndoHistory<number>();
    history.record(0, 1);
    history.record(1, 2);
    expect(history.undo()).toBe(1);
    history.record(1, 5);
    expect(history.canRedo).toBe(false);
    expect(history.undo()).toBe(1);
    expect(history.undo()).toBe(0);
  });

  it('ignores edits that change nothing', () => {
    const store = new BodyStore(initial);
    store.setLatent(3, meanCode[3]);
    expect(store.canUndo).toBe(false);
  });
});

describe('state file', () => {
  it('round-trips the code by latent name', () => {
    const state: BodyState = { ...initial, code: meanCode.map((v) => v + 0.5) };
    const text = JSON.stringify(toStateFile(state, latents));
    const file = parseStateFile(text);
    expect(candidateFromStateFile(file, latents).candidate.code).toEqual(state.code);
    expect(() => parseStateFile('{"format":"x"}')).toThrow(/format/);
  });
});

describe('latent units', () => {
  const arm: LatentInfo = { index: 49, name: 'arm_length', group: 'skeleton', kind: 'measurement', mean: 0, sigma: 1,
    measurement: { name: 'arm_length', mean_m: 0.5, std_m: 0.03, units: 'm' } };

  it('maps centimeters to code and back', () => {
    const code = centimetersToCode(arm, centimeters(53));
    expect(code).toBeCloseTo(1);
    expect(codeToCentimeters(arm, code)).toBeCloseTo(53);
  });

  it('soft-tissue sampling keeps every skeleton latent', () => {
    const code = meanCode.map((v) => v + 0.3);
    const sampled = sampleCode(latents, code, 2, 'soft', seededUniform(1));
    latents.forEach((l, i) => {
      if (l.group === 'skeleton') expect(sampled[i]).toBe(code[i]);
    });
    expect(sampled.slice(51).some((v, i) => v !== code[51 + i])).toBe(true);
  });
});
