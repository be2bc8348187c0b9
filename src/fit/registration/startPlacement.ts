/** Where registration puts the model body at its start: the mean body's soles on the scan's
 * floor and its centre over the scan's. A scan shorter than a standing person (a body part, or
 * not a body at all) has its lowest point on the floor too, wherever along the body it starts;
 * for it the start is searched along the height: the model body is lowered step by step, its
 * centre put over the scan's at each height, and the height where the scan lies nearest to the
 * body's surface (median) is kept. The fit then decides whether the part is a body's. */
import type { ClosestPointSearch } from '../../geometry/closestPoint';

export type Translation = [number, number, number];

/** Points of the scan sample the height search looks at. */
const SEARCH_POINTS = 2000;
/** Step of the height search, metres. */
const SEARCH_STEP_M = 0.025;

function median(values: number[]): number {
  if (values.length === 0) return NaN;
  const sorted = values.slice().sort((a, b) => a - b);
  return sorted[Math.floor(sorted.length / 2)];
}

function horizontalCentre(points: ArrayLike<number>, zLow = -Infinity, zHigh = Infinity): [number, number] {
  const xs: number[] = [], ys: number[] = [];
  for (let i = 0; i < points.length; i += 3) {
    if (points[i + 2] < zLow || points[i + 2] > zHigh) continue;
    xs.push(points[i]);
    ys.push(points[i + 1]);
  }
  return [median(xs), median(ys)];
}

function lowest(points: ArrayLike<number>): number {
  let low = Infinity;
  for (let i = 2; i < points.length; i += 3) low = Math.min(low, points[i]);
  return low;
}

/** The start move of the rest skin onto the scan; `search`: the rest skin's triangle index,
 * used only when `partial` asks for the height search. */
export function startTranslation(restSkin: Float32Array, scanSample: Float32Array, partial: boolean,
  search: ClosestPointSearch | null): Translation {
  const floor = lowest(scanSample);
  const soles = lowest(restSkin);
  const [sx, sy] = horizontalCentre(scanSample);
  if (!partial || search === null) {
    const [mx, my] = horizontalCentre(restSkin);
    return [sx - mx, sy - my, floor - soles];
  }
  let top = -Infinity, bodyTop = -Infinity;
  for (let i = 2; i < scanSample.length; i += 3) top = Math.max(top, scanSample[i]);
  for (let i = 2; i < restSkin.length; i += 3) bodyTop = Math.max(bodyTop, restSkin[i]);
  const stride = Math.max(1, Math.floor(scanSample.length / 3 / SEARCH_POINTS));
  const picked: number[] = [];
  for (let i = 0; i < scanSample.length / 3; i += stride) picked.push(scanSample[3 * i], scanSample[3 * i + 1], scanSample[3 * i + 2]);
  const queries = new Float32Array(picked.length);
  let best: { distance: number; move: Translation } = { distance: Infinity, move: [0, 0, floor - soles] };
  // Lowered from the soles on the floor down to the crown at the scan's top.
  const deepest = (top - floor) - (bodyTop - soles);
  for (let drop = 0; drop >= deepest - SEARCH_STEP_M; drop -= SEARCH_STEP_M) {
    const tz = floor - soles + drop;
    const [mx, my] = horizontalCentre(restSkin, floor - tz, top - tz);
    if (!Number.isFinite(mx)) continue;
    const move: Translation = [sx - mx, sy - my, tz];
    for (let i = 0; i < picked.length; i += 3) {
      queries[i] = picked[i] - move[0];
      queries[i + 1] = picked[i + 1] - move[1];
      queries[i + 2] = picked[i + 2] - move[2];
    }
    const found = search.closestPointsOnSurface(queries);
    const distance = median(Array.from(found.distanceSquared));
    if (distance < best.distance) best = { distance, move };
  }
  return best.move;
}
