/** The whole scan import as one pure function (the worker runs it; tests call it directly):
 * bytes → positions → validated → meters → rigidly aligned to the mean skin (Kabsch). */
import { readScanPositions, type ScanFormat } from './scanFile';
import { validateScanPositions } from './scanValidation';
import { guessUnits, scalePositions, type LengthUnit } from './scanUnits';
import { applyRigid, kabschTransform, type RigidTransform } from './rigidAlignment';

/** A scan this close to the mean skin's frame is taken to be in the model's frame already (a
 * scan registered by our template pipeline) and left as it is: aligning a person's centroid to
 * the mean body's shifts a taller or heavier person off the frame the model decodes in (on
 * the example scans it raised the fitted skin error by 1–4 mm). Bodies in the model's frame
 * differ from the mean's centroid by up to ~10 cm (no anchor such as the feet or the hips
 * is shared); a scan from elsewhere (feet at z = 0, turned) is far outside these limits. */
const SAME_FRAME_DEGREES = 3;
const SAME_FRAME_METERS = 0.15;

function rotationDegrees(transform: RigidTransform): number {
  const r = transform.rotation;
  const cos = Math.min(1, Math.max(-1, (r[0] + r[4] + r[8] - 1) / 2));
  return (Math.acos(cos) * 180) / Math.PI;
}

export interface ImportedScan {
  name: string;
  format: ScanFormat;
  unit: LengthUnit;
  heightM: number;
  /** The scan in meters, rigidly aligned to the mean skin (3N). */
  skin: Float32Array;
  /** RMS distance to the mean skin after alignment, in meters (how different the person is). */
  alignedRmsM: number;
  /** False when the scan was already in the model's frame and was left as it is. */
  moved: boolean;
}

export function importScan(name: string, bytes: Uint8Array, meanSkin: Float32Array): ImportedScan {
  const { format, positions } = readScanPositions(name, bytes);
  validateScanPositions(positions, meanSkin.length / 3);
  const units = guessUnits(positions);
  const inMeters = units.toMeters === 1 ? positions : scalePositions(positions, units.toMeters);
  const transform = kabschTransform(inMeters, meanSkin);
  const t = transform.translation;
  const moved = rotationDegrees(transform) > SAME_FRAME_DEGREES || Math.hypot(t[0], t[1], t[2]) > SAME_FRAME_METERS;
  const aligned = moved ? applyRigid(inMeters, transform) : inMeters;
  let sum = 0;
  for (let i = 0; i < aligned.length; i++) sum += (aligned[i] - meanSkin[i]) ** 2;
  return { name, format, unit: units.unit, heightM: units.heightM, skin: aligned,
    alignedRmsM: Math.sqrt(sum / (aligned.length / 3)), moved };
}

/** The sentence shown to the user about the units. */
export function describeUnits(scan: ImportedScan): string {
  const names: Record<LengthUnit, string> = { m: 'meters', cm: 'centimeters', mm: 'millimeters' };
  return `read as ${names[scan.unit]} (height ${(scan.heightM * 100).toFixed(1)} cm), ${scan.moved ? 'aligned to the model' : 'already in the model\'s frame'}`;
}
