/** The whole scan import as one pure function (the worker runs it; tests call it directly):
 * bytes → positions and faces → validated → meters → vertex order checked → mirrored back if
 * it was mirrored → rigidly aligned to the mean skin.
 *
 * Nothing here depends on where the scan was given: the units come from its size along its
 * longest axis, the vertex-order test from edge lengths, the mirror test from the best fits
 * with and without a reflection, and the alignment (Kabsch rotation, centroid across, soles at
 * the mean's sole height) is always applied. The same scan moved, turned or in other units
 * imports to the same aligned skin, up to rounding; the fit then refines the placement
 * (src/fit/scanFit.ts). */
import { readScanFile, type ScanFormat } from './scanFile';
import { validateScanPositions } from './scanValidation';
import { guessUnits, scalePositions, zExtent, type LengthUnit } from './scanUnits';
import { alignToSkin, applyRigid, kabschTransform, reflectX, rmsDistance, rotationDegrees, type RigidTransform } from './rigidAlignment';
import { checkVertexOrder } from './vertexOrder';

/** How the file's faces compare with the template's: none listed, the template's triangles
 * (in any order and corner rotation), or others (ignored either way). */
export type ScanFacesFound = 'none' | 'template' | 'template-reversed' | 'different';

export interface ImportedScan {
  name: string;
  format: ScanFormat;
  unit: LengthUnit;
  /** Height of the aligned scan (its z extent), meters. */
  heightM: number;
  /** The scan in meters, rigidly aligned to the mean skin (3N). */
  skin: Float32Array;
  /** RMS distance to the mean skin after alignment, in meters (how different the person is). */
  alignedRmsM: number;
  /** True when the scan was a mirror image (x negated, as exporters with left-handed axes
   * write) and was mirrored back before the alignment. */
  mirrored: boolean;
  /** The rigid move from the file's coordinates (in meters, mirrored back when `mirrored`) to
   * `skin`, and its size: rotation in degrees, translation in meters. */
  placement: RigidTransform;
  turnedDegrees: number;
  movedM: number;
  faces: ScanFacesFound;
  /** Share of the template's edges stretched on the scan (vertexOrder.ts; 0 for a registered scan). */
  stretchedEdgeShare: number;
  /** Sentences for the user about what was done to the scan or found in it. */
  notes: string[];
}

/** Whether the scan is a mirror image: the best rigid fit of its mirror image to the mean skin
 * is closer than the best rigid fit of the scan itself. A body is far from mirror symmetric
 * once its vertex labels are read (the left hand's vertices lie on the right): on the example
 * scans the wrong choice lies 6–10 times farther (RMS: 199–235 mm against 19–41 mm). */
export function isMirrored(scanM: Float32Array, meanSkin: Float32Array): { mirrored: boolean; properRmsM: number; reflectedRmsM: number } {
  const fit = (points: Float32Array): number => rmsDistance(applyRigid(points, kabschTransform(points, meanSkin)), meanSkin);
  const properRmsM = fit(scanM);
  const reflectedRmsM = fit(reflectX(scanM));
  return { mirrored: reflectedRmsM < properRmsM, properRmsM, reflectedRmsM };
}

/** `templateFaces`: the template's triangles (the scan session's `ready.faces`). */
export function importScan(name: string, bytes: Uint8Array, meanSkin: Float32Array, templateFaces: Uint32Array): ImportedScan {
  const vertexCount = meanSkin.length / 3;
  const { format, positions, faces } = readScanFile(name, bytes);
  validateScanPositions(positions, vertexCount);
  faces?.checkRange(vertexCount);
  const units = guessUnits(positions);
  const inMeters = units.toMeters === 1 ? positions : scalePositions(positions, units.toMeters);
  const order = checkVertexOrder(inMeters, meanSkin, templateFaces);
  const { mirrored } = isMirrored(inMeters, meanSkin);
  const { aligned, transform } = alignToSkin(mirrored ? reflectX(inMeters) : inMeters, meanSkin);
  const notes: string[] = [];
  if (mirrored) notes.push('The scan was mirrored (left-handed axes: its left and right sides were swapped) and was mirrored back.');
  let facesFound: ScanFacesFound = 'none';
  if (faces) {
    const comparison = faces.compare(templateFaces, vertexCount);
    facesFound = comparison === 'same' ? 'template' : comparison === 'reversed' ? 'template-reversed' : 'different';
    // A mirroring exporter may reverse every triangle to keep the normals outward.
    if (comparison === 'different' || (comparison === 'reversed' && !mirrored)) {
      notes.push(comparison === 'different' ? 'The file\'s faces differ from the template\'s and are ignored.'
        : 'The file\'s faces are the template\'s with every triangle reversed (normals inward); they are ignored.');
    }
  }
  const t = transform.translation;
  return {
    name, format, unit: units.unit, heightM: zExtent(aligned), skin: aligned, alignedRmsM: rmsDistance(aligned, meanSkin),
    mirrored, placement: transform, turnedDegrees: rotationDegrees(transform.rotation), movedM: Math.hypot(t[0], t[1], t[2]),
    faces: facesFound, stretchedEdgeShare: order.stretchedShare, notes,
  };
}

/** The sentence shown to the user about the units and the placement. */
export function describeUnits(scan: ImportedScan): string {
  const names: Record<LengthUnit, string> = { m: 'meters', cm: 'centimeters', mm: 'millimeters' };
  const placed = scan.turnedDegrees < 0.5 && scan.movedM < 0.005 ? 'already in the model\'s frame'
    : `aligned to the model (turned ${scan.turnedDegrees.toFixed(1)}°, moved ${(scan.movedM * 100).toFixed(1)} cm)`;
  return `read as ${names[scan.unit]} (height ${(scan.heightM * 100).toFixed(1)} cm)${scan.mirrored ? ', mirrored back' : ''}, ${placed}`;
}
