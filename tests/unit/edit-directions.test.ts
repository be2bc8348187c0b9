/** Measurement sliders move the code along the bundle's edit directions: the checks on the
 * bundle's rows, the move itself, and its undo step; on each bundle, a circumference's
 * direction leaves every skeleton latent alone (the bones stay). */
import { describe, expect, it } from 'vitest';
import type { LatentInfo, ModelInfo } from '../../src/model/bundleTypes';
import { editAlong, editDirections } from '../../src/model/latentSpace';
import { BodyStore } from '../../src/ui/bodyStore';
import { hasBundleFile, readBundleJson, sexes } from './bundleFiles';

const latent = (index: number, group: 'skeleton' | 'soft', kind: 'learned' | 'measurement'): LatentInfo => ({
  index, name: `${kind}_${index}`, group, kind, mean: 0, sigma: 1,
  measurement: kind === 'measurement' ? { mean_m: 1, std_m: 0.05, unit: 'm' } : null,
} as unknown as LatentInfo);
// skeleton: learned 0, measurement 1; soft: learned 2, measurement 3
const latents = [latent(0, 'skeleton', 'learned'), latent(1, 'skeleton', 'measurement'),
  latent(2, 'soft', 'learned'), latent(3, 'soft', 'measurement')];

describe('edit directions', () => {
  it('are read per measurement latent and checked', () => {
    const directions = editDirections(latents, { about: 'x', measurement_1: [0.5, 1, 0, 0], measurement_3: [0, 0, -2, 1] });
    expect(Array.from(directions!.get(1)!)).toEqual([0.5, 1, 0, 0]);
    expect(Array.from(directions!.get(3)!)).toEqual([0, 0, -2, 1]);
    expect(editDirections(latents, undefined)).toBeNull();
    expect(() => editDirections(latents, { measurement_1: [0.5, 1, 0, 0] })).toThrow(/measurement_3 is not a list of 4/);
    expect(() => editDirections(latents, { measurement_1: [0.5, 1, 0, 0], measurement_3: [0, 0, NaN, 1] })).toThrow(/non-finite/);
    // Its own input by exactly one, the other inputs and the other layer not at all.
    expect(() => editDirections(latents, { measurement_1: [0.5, 0.9, 0, 0], measurement_3: [0, 0, -2, 1] })).toThrow(/moves measurement_1 by 0.9/);
    expect(() => editDirections(latents, { measurement_1: [0.5, 1, 0, 0], measurement_3: [0.1, 0, -2, 1] })).toThrow(/moves learned_0 by 0.1/);
    expect(() => editDirections(latents, { measurement_1: [0.5, 1, 0, 0.2], measurement_3: [0, 0, -2, 1] })).toThrow(/moves measurement_3/);
  });

  it('move the code with the input, as one undo step per drag', () => {
    const direction = Float64Array.from([0.5, 1, 0, 0]);
    expect(editAlong([1, 2, 3, 4], 1, 2.5, direction)).toEqual([1.25, 2.5, 3, 4]);
    expect(editAlong([1, 2, 3, 4], 1, 2.5, null)).toEqual([1, 2.5, 3, 4]);
    const store = new BodyStore({ sex: 'female', code: [0, 0, 0, 0], densityKgPerM3: 1000 });
    store.setMeasurement(1, 0.5, direction, 'drag');
    store.setMeasurement(1, 1.0, direction, 'drag');
    expect(store.state.code).toEqual([0.5, 1, 0, 0]);
    store.undo();
    expect(store.state.code).toEqual([0, 0, 0, 0]);
  });

  it.each(sexes.filter((sex) => hasBundleFile(`${sex}/model.json`)))('of the %s bundle pass the checks; circumferences keep the skeleton latents', (sex) => {
    const info = readBundleJson<ModelInfo>(`${sex}/model.json`);
    const directions = editDirections(info.latents, info.measurement_edit_directions)!;
    const measurements = info.latents.filter((l) => l.kind === 'measurement');
    expect(directions.size).toBe(7);
    for (const m of measurements.filter((l) => l.group === 'soft')) {
      const row = directions.get(m.index)!;
      expect(info.latents.filter((l) => l.group === 'skeleton').every((l) => row[l.index] === 0)).toBe(true);
      expect(info.latents.some((l) => l.group === 'soft' && l.kind === 'learned' && row[l.index] !== 0)).toBe(true);
    }
  });
});
