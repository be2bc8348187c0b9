/** Places a raw scan in the model's frame without help: metres, z up, +x the body's left,
 * −y the front, feet at z = 0, centred in x/y. Pure: points in, a transform, the cleaned
 * points and one decision per question (units, up, facing, mirror, floor, stray pieces), each
 * with a confidence and a note in words for a one-click correction.
 *
 * The order matters: stray points and fragments go first (on a grid scaled to the scan, so
 * before its units are known), then the floor (a flat patch at one end with the body on one
 * side, which also gives the up axis and the feet's level exactly), then the fragments the
 * floor's removal leaves. Up is the longest principal axis of what is left, its sign from
 * the head being the narrow end; the left-right axis is the wider of the two across it (the
 * arms in the A-pose), and the front is where the feet point. */
import { frontSide, headEnd } from './bodyCues';
import { findFloor, type FloorPlane } from './floorPlane';
import { cross3, dot3, normalize3, principalAxes, quantile } from './principalAxes';
import { ScanError } from '../scanError';
import { formatCount } from './rawScan';
import { voxelize, voxelPieces } from './voxelGrid';

export type LengthUnitGuess = 'm' | 'cm' | 'mm' | 'in';

export interface PlacementDecision {
  /** The choice, short: "+Y", "mm", "removed". */
  choice: string;
  /** 0 (a guess) to 1 (certain). */
  confidence: number;
  confident: boolean;
  /** "up axis: +Y (confident)". */
  note: string;
}

export interface PlacementTransform {
  /** Row-major 3×3 rotation (determinant +1). */
  rotation: Float64Array;
  /** File units to metres. */
  scale: number;
  /** Whether the file's x is flipped before the rotation (a mirrored, left-handed frame). */
  mirrored: boolean;
  /** Metres, added last. */
  translation: Float64Array;
}

export interface ScanPlacement {
  transform: PlacementTransform;
  /** The kept points in the model's frame, metres. */
  points: Float32Array;
  /** Triangles among the kept points, numbered as `points`; null for a point cloud. */
  faces: Uint32Array | null;
  /** The file's index of each kept point. */
  kept: Uint32Array;
  heightM: number;
  decisions: {
    units: PlacementDecision;
    up: PlacementDecision;
    facing: PlacementDecision;
    mirror: PlacementDecision;
    floor: PlacementDecision;
    strays: PlacementDecision;
  };
}

/** q = scale · R · F · p + t, with F flipping x when mirrored. */
export function applyPlacement(transform: PlacementTransform, positions: Float32Array): Float32Array {
  const out = new Float32Array(positions.length);
  const r = transform.rotation, s = transform.scale, t = transform.translation;
  const flip = transform.mirrored ? -1 : 1;
  for (let i = 0; i < positions.length; i += 3) {
    const x = flip * positions[i], y = positions[i + 1], z = positions[i + 2];
    for (let k = 0; k < 3; k++) out[i + k] = s * (r[3 * k] * x + r[3 * k + 1] * y + r[3 * k + 2] * z) + t[k];
  }
  return out;
}

/** A standing adult, in metres; the units' ranges do not overlap. */
const MIN_HEIGHT_M = 1.0;
const MAX_HEIGHT_M = 2.3;
const UNITS: readonly { unit: LengthUnitGuess; toMeters: number }[] = [
  { unit: 'm', toMeters: 1 }, { unit: 'cm', toMeters: 0.01 }, { unit: 'mm', toMeters: 0.001 }, { unit: 'in', toMeters: 0.0254 },
];
/** Grid cells per body length for the stray-piece clustering (about 3 cm on an adult). */
const CELLS_PER_LENGTH = 60;
/** A piece smaller than this share of the scan's points is a stray or a fragment. */
const PIECE_SHARE = 0.02;
/** Fewer points than this cannot show a head, shoulders and feet. */
const MIN_POINTS = 500;

const decision = (question: string, choice: string, confidence: number, detail = ''): PlacementDecision => {
  const confident = confidence >= 0.5;
  return { choice, confidence, confident, note: `${question}: ${choice} (${confident ? 'confident' : 'unsure'})${detail ? `, ${detail}` : ''}` };
};

/** A direction in the file's axes: "+Y" when within 15° of one, else its components. */
export function describeDirection(v: ArrayLike<number>): string {
  const names = ['X', 'Y', 'Z'];
  for (let k = 0; k < 3; k++) {
    if (Math.abs(v[k]) >= Math.cos((15 * Math.PI) / 180)) return `${v[k] > 0 ? '+' : '−'}${names[k]}`;
  }
  return `(${[0, 1, 2].map((k) => v[k].toFixed(2)).join(', ')})`;
}

function projections(points: Float32Array, keep: Uint8Array | null, axis: ArrayLike<number>): Float64Array {
  const out = new Float64Array(points.length / 3);
  let n = 0;
  for (let i = 0; i < points.length / 3; i++) {
    if (keep && !keep[i]) continue;
    out[n++] = axis[0] * points[3 * i] + axis[1] * points[3 * i + 1] + axis[2] * points[3 * i + 2];
  }
  return out.slice(0, n);
}

/** Drops every point outside the pieces holding at least PIECE_SHARE of the points. */
function dropStrayPieces(points: Float32Array, faces: Uint32Array | null, keep: Uint8Array, cell: number): { removed: number; pieces: number } {
  const grid = voxelize(points, keep, cell);
  const { pieceOf, pointCounts } = voxelPieces(grid, faces);
  const total = pointCounts.reduce((a, b) => a + b, 0);
  const kept = pointCounts.map((n) => n >= PIECE_SHARE * total);
  kept[0] = true;
  let removed = 0;
  for (let i = 0; i < keep.length; i++) {
    if (!keep[i]) continue;
    if (!kept[pieceOf[grid.voxelOf[i]]]) {
      keep[i] = 0;
      removed++;
    }
  }
  return { removed, pieces: kept.filter((k) => !k).length };
}

function weightedMedian(values: number[], weights: number[]): number {
  const order = values.map((_, i) => i).sort((a, b) => values[a] - values[b]);
  const half = weights.reduce((a, b) => a + b, 0) / 2;
  let sum = 0;
  for (const i of order) {
    sum += weights[i];
    if (sum >= half) return values[i];
  }
  return values[order[order.length - 1]] ?? 0;
}

function samplesOf(points: Float32Array, keep: Uint8Array, cell: number): Float64Array {
  return voxelize(points, keep, cell).centroids;
}

function chooseUnits(heightRaw: number): { unit: LengthUnitGuess; toMeters: number; decision: PlacementDecision } {
  for (const { unit, toMeters } of UNITS) {
    const h = heightRaw * toMeters;
    if (h >= MIN_HEIGHT_M && h <= MAX_HEIGHT_M) {
      return { unit, toMeters, decision: decision('units', unit, 0.9, `${(h * 100).toFixed(0)} cm tall`) };
    }
  }
  // No unit gives an adult's height: the one nearest 1.7 m, flagged.
  const best = [...UNITS].sort((a, b) => Math.abs(Math.log(heightRaw * a.toMeters / 1.7)) - Math.abs(Math.log(heightRaw * b.toMeters / 1.7)))[0];
  const h = heightRaw * best.toMeters;
  return { ...best, decision: decision('units', best.unit, 0.2, `${(h * 100).toFixed(0)} cm tall, outside an adult's 100–230 cm`) };
}

export interface RawPoints {
  positions: Float32Array;
  faces: Uint32Array | null;
}

/** The one-click corrections: each replaces what placement decided (a flip turns the
 * decided direction round; `mirrored` flips the file's x first). */
export interface PlacementCorrections {
  unit?: LengthUnitGuess;
  flipUp?: boolean;
  flipFacing?: boolean;
  mirrored?: boolean;
}

const BY_HAND = 'set by hand';

function mirrorDecision(mirrored: boolean, hasFaces: boolean, balance: number): PlacementDecision {
  const choice = mirrored ? 'mirrored back' : 'as in the file';
  if (!hasFaces) {
    return decision('mirror', choice, 0, 'a point cloud has no triangles whose winding could tell a mirrored file, and a body\'s two sides look alike');
  }
  const detail = mirrored
    ? `its triangles wind clockwise seen from outside (balance ${balance.toFixed(2)}), as a left-handed frame makes them`
    : `its triangles wind counter-clockwise seen from outside (balance ${balance.toFixed(2)}), as the file formats ask`;
  return decision('mirror', choice, Math.min(1, Math.abs(balance) / (2 * WINDING_DECIDES)), Math.abs(balance) > WINDING_DECIDES ? detail
    : `its triangles' winding is mixed (balance ${balance.toFixed(2)}), so it cannot tell a mirrored file`);
}

/** Signed volume enclosed by the triangles over the total of their tetrahedra's volumes about
 * the centroid, −1 to 1: near 1 when they wind counter-clockwise seen from outside, as OBJ,
 * PLY, STL and glTF all have them; near −1 when they wind the other way, which is what a
 * left-handed (mirrored) frame makes of them; near 0 when the winding is mixed or the surface
 * is open too much to tell. */
export function windingBalance(positions: Float32Array, faces: Uint32Array): number {
  const count = positions.length / 3;
  let cx = 0, cy = 0, cz = 0;
  for (let i = 0; i < count; i++) { cx += positions[3 * i]; cy += positions[3 * i + 1]; cz += positions[3 * i + 2]; }
  cx /= count; cy /= count; cz /= count;
  let signed = 0, total = 0;
  for (let f = 0; f < faces.length; f += 3) {
    const a = 3 * faces[f], b = 3 * faces[f + 1], c = 3 * faces[f + 2];
    const ax = positions[a] - cx, ay = positions[a + 1] - cy, az = positions[a + 2] - cz;
    const bx = positions[b] - cx, by = positions[b + 1] - cy, bz = positions[b + 2] - cz;
    const qx = positions[c] - cx, qy = positions[c + 1] - cy, qz = positions[c + 2] - cz;
    const volume = ax * (by * qz - bz * qy) - ay * (bx * qz - bz * qx) + az * (bx * qy - by * qx);
    signed += volume;
    total += Math.abs(volume);
  }
  return total > 0 ? signed / total : 0;
}

/** A balance beyond this (either way) is taken as the file's winding; between, it is unknown.
 * A closed body wound one way gives 0.3 to 0.8 (its concave parts, the arms against the torso,
 * add tetrahedra of the other sign), a surface wound both ways about 0. */
const WINDING_DECIDES = 0.2;

/** A body's two sides look alike, so its shape cannot tell a mirrored file; its triangles'
 * winding can, once the floor and stray pieces are gone (a floor patch under the feet encloses
 * as much volume with the body's centre as the body itself, wound either way). So the scan is
 * placed as it comes, and placed again mirrored when the body's triangles wind the wrong way. */
export function placeRawScan(scan: RawPoints, corrections: PlacementCorrections = {}): ScanPlacement {
  if (corrections.mirrored !== undefined) {
    const placed = placeAs(scan, corrections, corrections.mirrored);
    return { ...placed, decisions: { ...placed.decisions, mirror: decision('mirror', corrections.mirrored ? 'mirrored back' : 'as in the file', 1, BY_HAND) } };
  }
  let placed = placeAs(scan, corrections, false);
  const balance = placed.faces && placed.faces.length > 0 ? windingBalance(placed.points, placed.faces) : 0;
  const mirrored = balance < -WINDING_DECIDES;
  if (mirrored) placed = placeAs(scan, corrections, true);
  return { ...placed, decisions: { ...placed.decisions, mirror: mirrorDecision(mirrored, placed.faces !== null, balance) } };
}

function placeAs(scan: RawPoints, corrections: PlacementCorrections, mirrored: boolean): ScanPlacement {
  const count = scan.positions.length / 3;
  if (count < MIN_POINTS) {
    throw new ScanError('implausible-size', `the scan has ${formatCount(count)} points, too few to be a body (a body scan has tens of thousands)`);
  }
  const points = mirrored ? scan.positions.map((v, i) => (i % 3 === 0 ? -v : v)) : scan.positions;
  const keep = new Uint8Array(count).fill(1);

  // A length scale before the units are known: the widest robust extent over the axes.
  const overall = principalAxes(points);
  let length = 0;
  for (const axis of overall.axes) {
    const along = projections(points, null, axis);
    length = Math.max(length, quantile(along, 0.995) - quantile(along, 0.005));
  }
  const cell = length / CELLS_PER_LENGTH;
  const first = dropStrayPieces(points, scan.faces, keep, cell);

  // The floor, if any, at one end of the long axis.
  const fine = cell / 2;
  let samples = samplesOf(points, keep, fine);
  const bodyAxes = principalAxes(samples);
  const floor: FloorPlane | null = findFloor(samples, fine, (0.2 * length) ** 2, bodyAxes.axes[0], 0.15 * length);
  let floorRemoved = 0;
  let second = { removed: 0, pieces: 0 };
  if (floor) {
    // The floor's own level and thickness from the points near its plane, each weighted by
    // the inverse of its grid cell's count, so the floor's wide area outweighs the soles
    // standing on it however densely either was sampled.
    const distance = (i: number): number =>
      floor.normal[0] * points[3 * i] + floor.normal[1] * points[3 * i + 1] + floor.normal[2] * points[3 * i + 2] - floor.offset;
    const nearMask = new Uint8Array(count);
    for (let i = 0; i < count; i++) if (keep[i] && Math.abs(distance(i)) < fine) nearMask[i] = 1;
    const nearGrid = voxelize(points, nearMask, fine);
    const near: number[] = [];
    const weights: number[] = [];
    for (let i = 0; i < count; i++) {
      if (!nearMask[i]) continue;
      near.push(distance(i));
      weights.push(1 / nearGrid.counts[nearGrid.voxelOf[i]]);
    }
    const middle = weightedMedian(near, weights);
    const deviation = weightedMedian(near.map((d) => Math.abs(d - middle)), weights);
    floor.offset += middle;
    const tolerance = Math.max(4 * 1.4826 * deviation, 0.0015 * length);
    for (let i = 0; i < count; i++) {
      if (!keep[i]) continue;
      if (distance(i) < tolerance) {
        keep[i] = 0;
        floorRemoved++;
      }
    }
    second = dropStrayPieces(points, scan.faces, keep, cell);
    samples = samplesOf(points, keep, fine);
  }

  // Up: the floor's normal, else the long axis signed by the head's end.
  let up: Float64Array;
  let upConfidence: number;
  let upDetail: string;
  if (floor) {
    up = floor.normal;
    upConfidence = 0.95;
    upDetail = 'from the floor';
  } else {
    const axis = principalAxes(samples).axes[0];
    const along = projections(Float32Array.from(samples), null, axis);
    const cue = headEnd(samples, axis, quantile(along, 0), quantile(along, 1));
    up = cue.sign > 0 ? axis : axis.map((v) => -v);
    upConfidence = Math.min(1, Math.max(0, cue.ratio - 1));
    upDetail = `head end ${cue.ratio.toFixed(1)}× narrower than the feet end`;
  }
  if (corrections.flipUp) {
    up = up.map((v) => -v);
    upConfidence = 1;
    upDetail = BY_HAND;
  }
  const heights = projections(points, keep, up);
  const keptCount = heights.length;
  const rank = Math.min(0.5, Math.max(3, 0.0002 * keptCount) / keptCount);
  const feetLevel = floor && !corrections.flipUp ? floor.offset : quantile(heights, rank);
  const top = quantile(heights, 1 - rank);
  const chosen = UNITS.find((u) => u.unit === corrections.unit);
  const units = chosen
    ? { ...chosen, decision: decision('units', chosen.unit, 1, `${((top - feetLevel) * chosen.toMeters * 100).toFixed(0)} cm tall, ${BY_HAND}`) }
    : chooseUnits(top - feetLevel);

  // Across: the wider axis (arms out in the A-pose) is left-right; the feet point to the front.
  const upAlong = projections(Float32Array.from(samples), null, up);
  const flat = Float64Array.from(samples);
  for (let i = 0; i < flat.length; i += 3) {
    const h = upAlong[i / 3];
    for (let k = 0; k < 3; k++) flat[i + k] -= h * up[k];
  }
  const across = principalAxes(flat).axes;
  const lateral = normalize3(across[0].map((v, k) => v - dot3(across[0], up) * up[k]));
  const depth = normalize3(cross3(up, lateral));
  const cue = frontSide(samples, up, feetLevel, top, depth);
  const flipFront = (cue.sign < 0) !== (corrections.flipFacing === true);
  const front = flipFront ? depth.map((v) => -v) : depth;
  const facingConfidence = corrections.flipFacing ? 1 : Math.min(1, cue.reach / 0.03);
  const facingDetail = corrections.flipFacing ? BY_HAND : `the feet reach ${(cue.reach * (top - feetLevel) * units.toMeters * 100).toFixed(1)} cm ahead of the shins`;

  // Rows of R: x = the body's left = (−front) × up, y = −front, z = up; a proper rotation.
  const back = front.map((v) => -v);
  const left = normalize3(cross3(back, up));
  const rotation = Float64Array.from([...left, ...back, ...up]);
  // The middle of the body's box across: its outermost points hardly move with how densely a
  // scanner sampled, where a centroid leans toward the densely sampled parts (face, hands).
  const middle = (axis: Float64Array): number => {
    const along = projections(points, keep, axis);
    return (quantile(along, rank) + quantile(along, 1 - rank)) / 2;
  };
  const cx = middle(left);
  const cy = middle(back);
  const s = units.toMeters;
  const transform: PlacementTransform = {
    rotation, scale: s, mirrored, translation: Float64Array.from([-s * cx, -s * cy, -s * feetLevel]),
  };

  const keptIndices = new Uint32Array(keptCount);
  const newIndex = new Int32Array(count).fill(-1);
  for (let i = 0, j = 0; i < count; i++) if (keep[i]) { keptIndices[j] = i; newIndex[i] = j++; }
  const keptPoints = new Float32Array(3 * keptCount);
  for (let j = 0; j < keptCount; j++) keptPoints.set(scan.positions.subarray(3 * keptIndices[j], 3 * keptIndices[j] + 3), 3 * j);
  let faces: Uint32Array | null = null;
  if (scan.faces) {
    const out = new Uint32Array(scan.faces.length);
    let n = 0;
    for (let f = 0; f < scan.faces.length; f += 3) {
      const a = newIndex[scan.faces[f]], b = newIndex[scan.faces[f + 1]], c = newIndex[scan.faces[f + 2]];
      if (a >= 0 && b >= 0 && c >= 0) {
        out[n++] = a; out[n++] = b; out[n++] = c;
      }
    }
    faces = out.slice(0, n);
  }

  const strayPoints = first.removed + second.removed;
  // Directions were found on the flipped points when mirrored; the notes speak of the file's.
  const inFile = (v: Float64Array): number[] => (mirrored ? [-v[0], v[1], v[2]] : Array.from(v));
  return {
    transform,
    points: applyPlacement(transform, keptPoints),
    faces,
    kept: keptIndices,
    heightM: (top - feetLevel) * s,
    decisions: {
      units: units.decision,
      up: decision('up axis', describeDirection(inFile(up)), upConfidence, upDetail),
      facing: decision('facing', describeDirection(inFile(front)), facingConfidence, facingDetail),
      // Decided by placeRawScan, which sees the placed body's winding.
      mirror: decision('mirror', mirrored ? 'mirrored back' : 'as in the file', 0),
      floor: floor
        ? decision('floor', 'removed', 0.9, `${formatCount(floorRemoved)} points on a flat patch of ${(floor.area * s * s).toFixed(2)} m² under the feet`)
        : decision('floor', 'none found', 0.7),
      strays: decision('stray pieces', strayPoints > 0 ? 'removed' : 'none found', 0.8,
        strayPoints > 0 ? `${formatCount(strayPoints)} points in ${formatCount(first.pieces + second.pieces)} pieces apart from the body` : ''),
    },
  };
}
