/** The arithmetic of the life-size calibration: the physical references a clinician holds
 * against the screen, and how a length on screen becomes CSS px per cm. */

export type CalibrationReference = 'card' | 'ruler';

/** ISO/IEC 7810 ID-1 (bank cards, ID cards, driving licences), in cm. */
export const ID1_CARD_CM = { width: 8.56, height: 5.398 } as const;
/** The stretch of ruler the bar is matched against, in cm. */
export const RULER_CM = 10;
/** What CSS calls a centimetre (96 px per inch); real screens differ, hence the calibration. */
export const NOMINAL_PX_PER_CM = 96 / 2.54;
/** Screens lie well inside this: a large wall display near 10 px/cm, a phone near 60 at zoom. */
export const PX_PER_CM_RANGE = { min: 5, max: 150 } as const;

/** The reference's long side in cm: the length the outline on screen is matched to. */
export function referenceLengthCm(reference: CalibrationReference): number {
  return reference === 'card' ? ID1_CARD_CM.width : RULER_CM;
}

export function pxPerCmFromLength(lengthPx: number, reference: CalibrationReference): number {
  return lengthPx / referenceLengthCm(reference);
}

export function lengthFromPxPerCm(pxPerCm: number, reference: CalibrationReference): number {
  return pxPerCm * referenceLengthCm(reference);
}

/** The outline's short side for a length (the card keeps its aspect; the ruler bar does not). */
export function referenceHeightPx(lengthPx: number, reference: CalibrationReference): number | null {
  return reference === 'card' ? (lengthPx * ID1_CARD_CM.height) / ID1_CARD_CM.width : null;
}

/** px per cm held to PX_PER_CM_RANGE, and to what the outline can show in `maxLengthPx`. */
export function clampPxPerCm(pxPerCm: number, reference: CalibrationReference, maxLengthPx = Infinity): number {
  const max = Math.min(PX_PER_CM_RANGE.max, pxPerCmFromLength(maxLengthPx, reference));
  return Math.min(Math.max(pxPerCm, PX_PER_CM_RANGE.min), Math.max(PX_PER_CM_RANGE.min, max));
}

/** The length change in CSS px a key asks for: arrows 1 px, with Shift or Page keys 10 px;
 * null for any other key. */
export function keyStepPx(key: string, shift: boolean): number | null {
  const fine = shift ? 10 : 1;
  switch (key) {
    case 'ArrowRight':
    case 'ArrowUp':
      return fine;
    case 'ArrowLeft':
    case 'ArrowDown':
      return -fine;
    case 'PageUp':
      return 10;
    case 'PageDown':
      return -10;
    default:
      return null;
  }
}
