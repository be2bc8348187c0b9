import { describe, expect, it } from 'vitest';
import { convexHull2D, convexHullPerimeter } from '../../src/geometry/convexHull';

describe('convex hull perimeter', () => {
  it('of a square with interior and collinear points is 4', () => {
    const xy = new Float64Array([0, 0, 1, 0, 1, 1, 0, 1, 0.5, 0.5, 0.5, 0, 0.2, 0.7, 1, 0.5]);
    expect(convexHullPerimeter(xy)).toBeCloseTo(4, 12);
    expect(convexHull2D(xy).length / 2).toBe(4);
  });

  it('of points on a circle approaches 2*pi*r', () => {
    const n = 2000;
    const xy = new Float64Array(2 * n);
    for (let i = 0; i < n; i++) {
      const angle = (2 * Math.PI * i) / n;
      xy[2 * i] = 0.15 * Math.cos(angle);
      xy[2 * i + 1] = 0.15 * Math.sin(angle);
    }
    expect(convexHullPerimeter(xy)).toBeCloseTo(2 * Math.PI * 0.15, 5);
  });

  it('of fewer than two points is zero, of two points twice their distance', () => {
    expect(convexHullPerimeter(new Float64Array([1, 1]))).toBe(0);
    expect(convexHullPerimeter(new Float64Array([0, 0, 3, 4]))).toBeCloseTo(10);
  });

  it('does not depend on the order of the points', () => {
    const xy = new Float64Array([3, 1, 0, 0, 2, 5, -1, 2, 1, 1, 4, 4]);
    const reversed = new Float64Array(xy.length);
    for (let i = 0; i < xy.length / 2; i++) {
      reversed[2 * i] = xy[xy.length - 2 - 2 * i];
      reversed[2 * i + 1] = xy[xy.length - 1 - 2 * i];
    }
    expect(convexHullPerimeter(reversed)).toBeCloseTo(convexHullPerimeter(xy), 12);
  });
});
