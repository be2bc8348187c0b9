/** Every state from a link, a file or a fit passes one check before it can reach the decoder:
 * the hostile values users sent (50, −1e6, 3.4e38, 1e308, NaN, a code of the wrong length, a
 * density of −5, 0 or 1e308) are refused or clamped, and each is said in a sentence. */
import { describe, expect, it } from 'vitest';
import { checkBodyState, DENSITY_RANGE_KG_PER_M3 } from '../../src/ui/stateValidation';
import { encodeStateHash, readStateHash } from '../../src/ui/urlState';
import { candidateFromStateFile, parseStateFile, toStateFile } from '../../src/ui/stateFile';
import { describeFitQuality } from '../../src/ui/fitQuality';
import { latentRange, LATENT_LIMIT_SIGMAS } from '../../src/model/latentSpace';
import type { LatentInfo } from '../../src/model/bundleTypes';
import { readBundleJson } from './bundleFiles';
import { codeInRange } from './latentChecks';

const latents: LatentInfo[] = Array.from({ length: 103 }, (_, i) => ({
  index: i, name: `latent_${i}`, group: i < 51 ? 'skeleton' : 'soft', kind: 'learned',
  mean: 0.01 * i, sigma: 1 + 0.001 * i, measurement: null,
}));
const meanCode = latents.map((l) => l.mean);

const withLatent = (index: number, value: number): number[] => meanCode.map((v, i) => (i === index ? value : v));

describe('checkBodyState', () => {
  it('passes a code inside the range unchanged, without a word', () => {
    const code = meanCode.map((v, i) => v + 0.5 * Math.sin(i));
    const checked = checkBodyState({ sex: 'female', code, densityKgPerM3: 1010 }, latents, 'The link');
    expect(checked.notes).toEqual([]);
    expect(checked.state!.code).toEqual(code);
    expect(checked.state!.densityKgPerM3).toBe(1010);
  });

  it.each([50, -1e6, 3.4e38, 1e308])('clamps a latent of %s to the model range and says so', (value) => {
    const checked = checkBodyState({ sex: 'female', code: withLatent(7, value), densityKgPerM3: null }, latents, 'The link');
    const { low, high } = latentRange(latents[7]);
    expect(checked.state!.code[7]).toBe(value > 0 ? high : low);
    expect(codeInRange(checked.state!.code, latents)).toBe(true);
    expect(checked.notes).toHaveLength(1);
    expect(checked.notes[0]).toMatch(new RegExp(`The link: 1 latent lay outside the model's range \\(±${LATENT_LIMIT_SIGMAS} σ.*latent_7`));
  });

  it.each([NaN, Infinity, -Infinity])('refuses a latent of %s, naming it', (value) => {
    const checked = checkBodyState({ sex: 'male', code: withLatent(12, value), densityKgPerM3: null }, latents, 'The state file');
    expect(checked.state).toBeNull();
    expect(checked.notes[0]).toMatch(/The state file: latent latent_12 is (NaN|Infinity|−Infinity).*not used/);
  });

  it('refuses a code of the wrong length', () => {
    const checked = checkBodyState({ sex: 'female', code: meanCode.slice(0, 87), densityKgPerM3: null }, latents, 'The link');
    expect(checked.state).toBeNull();
    expect(checked.notes[0]).toMatch(/code of 87 values, the female model has 103/);
  });

  it.each([[-5, DENSITY_RANGE_KG_PER_M3.low], [0, DENSITY_RANGE_KG_PER_M3.low], [1e308, DENSITY_RANGE_KG_PER_M3.high], [1500, DENSITY_RANGE_KG_PER_M3.high]])(
    'clamps a density of %s kg/m³ to the human range', (density, expected) => {
      const checked = checkBodyState({ sex: 'female', code: meanCode, densityKgPerM3: density }, latents, 'The link');
      expect(checked.state!.densityKgPerM3).toBe(expected);
      expect(checked.notes[0]).toMatch(/density of .* kg\/m³ is outside the 900–1100 kg\/m³ of human bodies/);
    });

  it('replaces a density that is not a number by the default, and says so', () => {
    const checked = checkBodyState({ sex: 'female', code: meanCode, densityKgPerM3: NaN }, latents, 'The link', 1010);
    expect(checked.state!.densityKgPerM3).toBe(1010);
    expect(checked.notes[0]).toMatch(/density NaN is not a number; 1010 kg\/m³ is used/);
  });

  it('does not re-clamp a clamped value after the float32 round trip of a link', () => {
    const first = checkBodyState({ sex: 'female', code: withLatent(3, 1e9), densityKgPerM3: 1010 }, latents, 'The link');
    const reading = readStateHash(encodeStateHash(first.state!));
    expect(reading.kind).toBe('state');
    if (reading.kind !== 'state') return;
    const again = checkBodyState(reading.candidate, latents, 'The link');
    expect(again.notes).toEqual([]);
    expect(codeInRange(again.state!.code, latents)).toBe(true);
  });
});

describe('readStateHash', () => {
  it('tells an empty hash from a broken one', () => {
    expect(readStateHash('').kind).toBe('empty');
    expect(readStateHash('#').kind).toBe('empty');
    const broken = ['#sex=alien&z=AAAA', '#sex=female', '#sex=female&z=%%%', '#sex=female&z=AAA'];
    for (const hash of broken) expect(readStateHash(hash)).toMatchObject({ kind: 'broken' });
  });

  it('reads the values as they are, for the check to judge', () => {
    const hash = encodeStateHash({ sex: 'male', code: withLatent(0, NaN), densityKgPerM3: 1e308 });
    const reading = readStateHash(hash);
    if (reading.kind !== 'state') throw new Error('expected a state');
    expect(Number.isNaN(reading.candidate.code[0])).toBe(true);
    expect(reading.candidate.densityKgPerM3).toBe(1e308);
    expect(reading.candidate.sex).toBe('male');
  });
});

describe('state files', () => {
  it('keeps a value that is not a number as NaN, so the check refuses the file', () => {
    const file = toStateFile({ sex: 'female', code: meanCode, densityKgPerM3: 1010 }, latents);
    (file.latents as Record<string, unknown>).latent_5 = 'fifty';
    const { candidate } = candidateFromStateFile(parseStateFile(JSON.stringify(file)), latents);
    expect(checkBodyState(candidate, latents, 'The state file').state).toBeNull();
  });

  it('names missing latents and refuses a file naming none of the model\'s', () => {
    const file = toStateFile({ sex: 'female', code: meanCode, densityKgPerM3: 1010 }, latents);
    delete file.latents.latent_9;
    const { candidate, notes } = candidateFromStateFile(file, latents);
    expect(candidate.code[9]).toBe(latents[9].mean);
    expect(notes[0]).toMatch(/no value for latent latent_9/);
    expect(() => candidateFromStateFile({ ...file, latents: { other: 1 } }, latents)).toThrow(/none of its latents/);
  });

  it('reads 1e309 in the JSON as Infinity and refuses it', () => {
    const text = JSON.stringify(toStateFile({ sex: 'female', code: meanCode, densityKgPerM3: 1010 }, latents))
      .replace('"latent_2":0.02', '"latent_2":1e309');
    const { candidate } = candidateFromStateFile(parseStateFile(text), latents);
    expect(candidate.code[2]).toBe(Infinity);
    expect(checkBodyState(candidate, latents, 'The state file').state).toBeNull();
  });
});

describe('describeFitQuality', () => {
  const info = readBundleJson<{ latents: LatentInfo[]; mean_code: number[] }>('female/model.json');

  it('calls a close fit of a body in range good', () => {
    const quality = describeFitQuality({ maeMm: 2.7, code: info.mean_code, latents: info.latents, sex: 'female', heightM: 1.7 });
    expect(quality.level).toBe('good');
    expect(quality.outsideRange).toEqual([]);
  });

  it('calls a far fit poor and names the other model as a cause', () => {
    const quality = describeFitQuality({ maeMm: 33, code: info.mean_code, latents: info.latents, sex: 'female', heightM: 1.2 });
    expect(quality.level).toBe('poor');
    expect(quality.text).toMatch(/Poor fit: .* 33 mm .*male body \(this is the female model\)/);
  });

  it('names a measurement outside the model range with that range in cm', () => {
    const leg = info.latents.find((l) => l.name === 'leg_length')!;
    const code = info.mean_code.map((v, i) => (i === leg.index ? leg.mean - 5 * leg.sigma : v));
    const quality = describeFitQuality({ maeMm: 3, code, latents: info.latents, sex: 'female', heightM: 1.3 });
    expect(quality.outsideRange).toEqual(['leg_length']);
    expect(quality.level).toBe('fair');
    expect(quality.text).toMatch(/Outside the model's range: this 130 cm body needs leg length \d+\.\d cm \(the model covers \d+\.\d–\d+\.\d cm\)/);
  });
});
