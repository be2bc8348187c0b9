/** A raw scan's placement (src/scan/rawImport.ts's summary) in the page's words: one line per
 * question placement answered (units, up, facing, mirror, floor, stray pieces), each flagged
 * when placement was unsure of it or when it was set by hand. Directions are named in the
 * file's own axes ("+Y"), read back from the placement's rotation. */
import type { PlacementSummary } from '../../scan/rawImport';
import type { LengthUnitGuess } from '../../scan/raw/placement';
import { formatCount, formatFixed, t } from '../i18n';

export type PlacementFlag = 'unsure' | 'by-hand' | null;

export interface PlacementLine {
  question: 'units' | 'up' | 'facing' | 'mirror' | 'floor' | 'strays';
  text: string;
  flag: PlacementFlag;
}

export const UNIT_WORDS: Record<LengthUnitGuess, string> = {
  m: 'scan.rawUnitM', cm: 'scan.rawUnitCm', mm: 'scan.rawUnitMm', in: 'scan.rawUnitIn',
};

/** The model's up (z) or front (−y) in the file's axes: a row of the rotation, x flipped back
 * when the file was mirrored. */
export function fileDirection(summary: Pick<PlacementSummary, 'rotation' | 'mirrored'>, which: 'up' | 'front'): [number, number, number] {
  const r = summary.rotation;
  const row = which === 'up' ? [r[6], r[7], r[8]] : [-r[3], -r[4], -r[5]];
  return [summary.mirrored ? -row[0] : row[0], row[1], row[2]];
}

/** "+Y" when within 15° of an axis of the file, else its components in the page's numbers. */
export function describeAxis(v: readonly number[]): string {
  const names = ['X', 'Y', 'Z'];
  const length = Math.hypot(v[0], v[1], v[2]) || 1;
  for (let k = 0; k < 3; k++) {
    const c = v[k] / length;
    if (Math.abs(c) >= Math.cos((15 * Math.PI) / 180)) return `${c > 0 ? '+' : '−'}${names[k]}`;
  }
  return `(${v.map((c) => formatFixed(c / length, 2)).join(' | ')})`;
}

function flagOf(summary: PlacementSummary, question: PlacementLine['question'], byHand: boolean): PlacementFlag {
  if (byHand) return 'by-hand';
  // A mirror image cannot be told from a body's shape, only from a mesh's winding: where that
  // cannot tell either (a point cloud), there is nothing the user could check by looking.
  if (question === 'mirror') return null;
  return summary.decisions[question].confident ? null : 'unsure';
}

/** The mirror line's words: set by hand, found from the triangles' winding, or not knowable. */
function mirrorWords(summary: PlacementSummary): string {
  const byHand = summary.corrections.mirrored !== undefined;
  if (summary.mirrored) return byHand ? 'scan.rawMirrored' : 'scan.rawMirroredWinding';
  return byHand || summary.decisions.mirror.confident ? 'scan.rawNotMirrored' : 'scan.rawMirrorUnknown';
}

export function placementLines(summary: PlacementSummary): PlacementLine[] {
  const c = summary.corrections;
  const heightCm = formatFixed(summary.heightM * 100, 0);
  const line = (question: PlacementLine['question'], text: string, byHand = false): PlacementLine =>
    ({ question, text, flag: flagOf(summary, question, byHand) });
  return [
    line('units', t('scan.rawUnits', { unit: t(UNIT_WORDS[summary.unit]), height: heightCm }), c.unit !== undefined),
    line('up', t('scan.rawUp', { axis: describeAxis(fileDirection(summary, 'up')) }), c.flipUp === true),
    line('facing', t('scan.rawFacing', { axis: describeAxis(fileDirection(summary, 'front')) }), c.flipFacing === true),
    line('mirror', t(mirrorWords(summary)), c.mirrored !== undefined),
    line('floor', t(summary.decisions.floor.choice === 'removed' ? 'scan.rawFloorRemoved' : 'scan.rawNoFloor')),
    line('strays', t(summary.decisions.strays.choice === 'removed' ? 'scan.rawStraysRemoved' : 'scan.rawNoStrays')),
  ];
}

/** How much of the file was kept, and what it is (a point cloud, or its triangles). */
export function keptWords(summary: PlacementSummary): string {
  const kind = summary.triangles > 0 ? t('scan.rawMesh', { triangles: formatCount(summary.triangles) }) : t('scan.rawPointCloud');
  return t('scan.rawKept', { kept: formatCount(summary.keptPoints), total: formatCount(summary.filePoints), kind });
}

/** The words of a line's flag (empty for none). */
export function flagWords(flag: PlacementFlag): string {
  return flag === 'unsure' ? t('scan.rawUnsure') : flag === 'by-hand' ? t('scan.rawByHand') : '';
}
