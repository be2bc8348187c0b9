/** The 2D convex hull of a tape's cut points (Andrew's monotone chain), as the Python side
 * computes it: points sorted by x then y, collinear points dropped (cross <= 0 pops). */

/** Hull vertices in counter-clockwise order, as a flat [x0, y0, x1, y1, ...] array. */
export function convexHull2D(xy: Float64Array): Float64Array {
  const count = xy.length >> 1;
  if (count < 2) return xy.slice();
  const order = Array.from({ length: count }, (_, i) => i);
  order.sort((a, b) => xy[2 * a] - xy[2 * b] || xy[2 * a + 1] - xy[2 * b + 1]);
  const hull: number[] = [];
  const cross = (o: number, a: number, b: number): number =>
    (xy[2 * a] - xy[2 * o]) * (xy[2 * b + 1] - xy[2 * o + 1]) -
    (xy[2 * a + 1] - xy[2 * o + 1]) * (xy[2 * b] - xy[2 * o]);
  const half = (sequence: number[]): number[] => {
    const chain: number[] = [];
    for (const q of sequence) {
      while (chain.length >= 2 && cross(chain[chain.length - 2], chain[chain.length - 1], q) <= 0) {
        chain.pop();
      }
      chain.push(q);
    }
    return chain;
  };
  const lower = half(order);
  const upper = half(order.slice().reverse());
  hull.push(...lower.slice(0, -1), ...upper.slice(0, -1));
  const out = new Float64Array(hull.length * 2);
  hull.forEach((index, k) => {
    out[2 * k] = xy[2 * index];
    out[2 * k + 1] = xy[2 * index + 1];
  });
  return out;
}

/** Closed perimeter of a polygon given as flat xy, in the units of the input. */
export function polygonPerimeter(xy: Float64Array): number {
  const count = xy.length >> 1;
  let total = 0;
  for (let i = 0; i < count; i++) {
    const j = (i + 1) % count;
    total += Math.hypot(xy[2 * j] - xy[2 * i], xy[2 * j + 1] - xy[2 * i + 1]);
  }
  return total;
}

export function convexHullPerimeter(xy: Float64Array): number {
  if (xy.length < 4) return 0;
  return polygonPerimeter(convexHull2D(xy));
}
