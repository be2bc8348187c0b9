/** The state as a small JSON file, latents keyed by name so a file survives a retrained
 * model with the same latent names; unknown names are ignored, missing ones take the mean. */
import type { LatentInfo, Sex } from '../model/bundleTypes';
import type { BodyState } from './bodyState';
import { t } from './i18n';
import type { StateCandidate } from './stateValidation';

export interface StateFile {
  format: 'tailorme-state';
  version: 1;
  sex: Sex;
  density_kg_per_m3: number;
  /** Latent values in code units, by latent name. */
  latents: Record<string, number>;
  /** For people reading the file; ignored on load. */
  measurements_cm?: Record<string, number>;
}

export function toStateFile(state: BodyState, latents: readonly LatentInfo[],
  measurementsCm?: Record<string, number>): StateFile {
  const values: Record<string, number> = {};
  latents.forEach((latent, i) => (values[latent.name] = state.code[i]));
  return {
    format: 'tailorme-state', version: 1, sex: state.sex, density_kg_per_m3: state.densityKgPerM3,
    latents: values, ...(measurementsCm ? { measurements_cm: measurementsCm } : {}),
  };
}

/** Parses and validates a file's text; throws an Error saying what is wrong. */
export function parseStateFile(text: string): StateFile {
  let data: unknown;
  try {
    data = JSON.parse(text);
  } catch {
    throw new Error(t('notes.fileNotJson'));
  }
  const file = data as Partial<StateFile>;
  if (file?.format !== 'tailorme-state') throw new Error(t('notes.fileFormat'));
  if (file.sex !== 'female' && file.sex !== 'male') throw new Error(t('notes.fileSex'));
  if (typeof file.latents !== 'object' || file.latents === null) throw new Error(t('notes.fileNoLatents'));
  return file as StateFile;
}

/** The state a file describes for a model's latents, unchecked (stateValidation.checkBodyState
 * checks it): a value that is not a number becomes NaN, so the check refuses the file rather
 * than quietly putting the mean in its place. Missing names take the latent mean, said in
 * the notes; a file naming none of the model's latents is refused. */
export function candidateFromStateFile(file: StateFile, latents: readonly LatentInfo[]): { candidate: StateCandidate; notes: string[] } {
  const notes: string[] = [];
  const missing = latents.filter((latent) => !(latent.name in file.latents));
  if (missing.length === latents.length) throw new Error(t('notes.fileForeignLatents'));
  if (missing.length > 0) {
    notes.push(missing.length === 1 ? t('notes.fileMissingOne', { name: missing[0].name })
      : t('notes.fileMissingMany', { count: missing.length }));
  }
  const code = latents.map((latent) => {
    if (!(latent.name in file.latents)) return latent.mean;
    const value = file.latents[latent.name];
    return typeof value === 'number' ? value : NaN;
  });
  const density = file.density_kg_per_m3 as unknown;
  const densityKgPerM3 = density === undefined ? null : typeof density === 'number' ? density : NaN;
  return { candidate: { sex: file.sex, code, densityKgPerM3 }, notes };
}
