/** The whole scan import as one pure function (the worker runs it; tests call it directly):
 * bytes → positions → validated → meters → rigidly aligned to the mean skin. */
import { readScanPositions, type ScanFormat } from './scanFile';
import { validateScanPositions } from './scanValidation';
import { guessUnits, scalePositions, type LengthUnit } from './scanUnits';
import { alignRigid } from './rigidAlignment';

export interface ImportedScan {
  name: string;
  format: ScanFormat;
  unit: LengthUnit;
  heightM: number;
  /** The scan in meters, rigidly aligned to the mean skin (3N). */
  skin: Float32Array;
  /** RMS distance to the mean skin after alignment, in meters (how different the person is). */
  alignedRmsM: number;
}

export function importScan(name: string, bytes: Uint8Array, meanSkin: Float32Array): ImportedScan {
  const { format, positions } = readScanPositions(name, bytes);
  validateScanPositions(positions, meanSkin.length / 3);
  const units = guessUnits(positions);
  const inMeters = units.toMeters === 1 ? positions : scalePositions(positions, units.toMeters);
  const { aligned } = alignRigid(inMeters, meanSkin);
  let sum = 0;
  for (let i = 0; i < aligned.length; i++) sum += (aligned[i] - meanSkin[i]) ** 2;
  return { name, format, unit: units.unit, heightM: units.heightM, skin: aligned,
    alignedRmsM: Math.sqrt(sum / (aligned.length / 3)) };
}

/** The sentence shown to the user about the units. */
export function describeUnits(scan: ImportedScan): string {
  const names: Record<LengthUnit, string> = { m: 'meters', cm: 'centimeters', mm: 'millimeters' };
  return `read as ${names[scan.unit]} (height ${(scan.heightM * 100).toFixed(1)} cm)`;
}
