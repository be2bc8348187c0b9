/** The fit benchmark's skeleton error (src/fit/skeletonError.ts), the same in the page and in
 * training/benchmark/fit_benchmark.py. */
import { describe, expect, it } from 'vitest';
import { skeletonErrorMm } from '../../src/fit/skeletonError';
import { applyRigid, type RigidTransform } from '../../src/scan/rigidAlignment';

/** Seeded points in a 1 m box. */
function points(count: number, seed: number): Float32Array {
  let s = seed;
  return Float32Array.from({ length: 3 * count }, () => (s = (s * 16807) % 2147483647) / 2147483647 - 0.5);
}

/** The turn by `degrees` about z and a move. */
function turnAboutZ(degrees: number, translation: [number, number, number]): RigidTransform {
  const c = Math.cos((degrees * Math.PI) / 180), s = Math.sin((degrees * Math.PI) / 180);
  return { rotation: Float64Array.from([c, -s, 0, s, c, 0, 0, 0, 1]), translation: Float64Array.from(translation) };
}

describe('the skeleton error, Eq. (10) outside E', () => {
  const n = 50;
  const truthSkin = points(n, 3);
  const truthWrap = truthSkin.map((v) => 0.9 * v);
  const move = turnAboutZ(120, [0.1, 0.2, -0.3]);
  const scanSkin = applyRigid(truthSkin, move);
  const movedWrap = applyRigid(truthWrap, move);
  const vertices = [1, 4, 9, 30];
  const decodedWith = (wrap: Float32Array): Float32Array => {
    const decoded = new Float32Array(6 * n);
    decoded.set(scanSkin, 0);
    decoded.set(wrap, 3 * n);
    return decoded;
  };

  it('is 0 for the true wrap in the scan\'s frame, whatever frame the truth is given in', () => {
    expect(skeletonErrorMm({ decoded: decodedWith(movedWrap), scanSkin, truthSkin, truthWrap, vertices })).toBeCloseTo(0, 3);
  });
  it('is the mean over the listed vertices and x, y, z of the absolute difference, in mm', () => {
    const wrap = movedWrap.slice();
    for (const v of vertices) wrap[3 * v] += 0.003; // 3 mm along x
    wrap[3 * 2 + 1] += 0.5; // a vertex not listed (in E) does not count
    expect(skeletonErrorMm({ decoded: decodedWith(wrap), scanSkin, truthSkin, truthWrap, vertices })).toBeCloseTo(1, 3);
  });
  it('refuses geometry of another vertex count and vertices that are not the body\'s', () => {
    expect(() => skeletonErrorMm({ decoded: new Float32Array(6 * (n - 1)), scanSkin, truthSkin, truthWrap, vertices })).toThrow(/vertices/);
    expect(() => skeletonErrorMm({ decoded: decodedWith(movedWrap), scanSkin, truthSkin, truthWrap, vertices: [n] })).toThrow(/not one of/);
  });
});
