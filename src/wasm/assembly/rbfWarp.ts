// @ts-nocheck: AssemblyScript (i32, f64, v128), compiled by asc, not by tsc.
// The triharmonic RBF warp of Section 5.3 (src/geometry/rbf.ts, warpPointsReference) with
// f64x2 SIMD: two points per vector, four per step, every center's position and weights
// splatted from a small table. The bundle's coefficients reach ~10^3 and cancel, so the sum
// needs float64 (float32 lanes were off by millimetres); the operations are the reference's,
// in its order and without fused multiply-adds, so the result is the same to the last bit.
// Re-exported by pushOut.ts: one module, built by `npm run build:wasm`.

let pointCapacity: i32 = 0;
let centerCapacity: i32 = 0;
/** Interleaved float32 points in, warped points out (3P each). */
let inPoints = new Float32Array(0);
let outPoints = new Float32Array(0);
/** The points as float64 coordinate planes, padded to a multiple of 4 (SoA). */
let planeX = new Float64Array(0);
let planeY = new Float64Array(0);
let planeZ = new Float64Array(0);
/** Per center: cx, cy, cz, wx, wy, wz (float64); then the 12 affine terms per axis. */
let centerTable = new Float64Array(0);
let affine = new Float64Array(12);

/** Buffers for up to `points` points and `centers` centers (kept when big enough). */
export function rbfSetup(points: i32, centers: i32): void {
  if (points > pointCapacity) {
    pointCapacity = points;
    const padded = (points + 3) & ~3;
    inPoints = new Float32Array(3 * points);
    outPoints = new Float32Array(3 * points);
    planeX = new Float64Array(padded);
    planeY = new Float64Array(padded);
    planeZ = new Float64Array(padded);
  }
  if (centers > centerCapacity) {
    centerCapacity = centers;
    centerTable = new Float64Array(6 * centers);
  }
}

export function rbfPointsPtr(): usize { return inPoints.dataStart; }
export function rbfOutputPtr(): usize { return outPoints.dataStart; }
export function rbfCentersPtr(): usize { return centerTable.dataStart; }
export function rbfAffinePtr(): usize { return affine.dataStart; }

/** Warps `count` points with `centers` centers: the table and affine terms written first. */
export function rbfWarp(count: i32, centers: i32): void {
  const padded = (count + 3) & ~3;
  for (let p = 0; p < padded; p++) {
    const inside = p < count;
    unchecked(planeX[p] = inside ? <f64>unchecked(inPoints[3 * p]) : 0);
    unchecked(planeY[p] = inside ? <f64>unchecked(inPoints[3 * p + 1]) : 0);
    unchecked(planeZ[p] = inside ? <f64>unchecked(inPoints[3 * p + 2]) : 0);
  }
  const ax0 = f64x2.splat(unchecked(affine[0])), ax1 = f64x2.splat(unchecked(affine[1]));
  const ax2 = f64x2.splat(unchecked(affine[2])), ax3 = f64x2.splat(unchecked(affine[3]));
  const ay0 = f64x2.splat(unchecked(affine[4])), ay1 = f64x2.splat(unchecked(affine[5]));
  const ay2 = f64x2.splat(unchecked(affine[6])), ay3 = f64x2.splat(unchecked(affine[7]));
  const az0 = f64x2.splat(unchecked(affine[8])), az1 = f64x2.splat(unchecked(affine[9]));
  const az2 = f64x2.splat(unchecked(affine[10])), az3 = f64x2.splat(unchecked(affine[11]));
  const xs = planeX.dataStart, ys = planeY.dataStart, zs = planeZ.dataStart;
  const table = centerTable.dataStart;
  const tableEnd = table + (<usize>(6 * centers) << 3);
  for (let p = 0; p < padded; p += 4) {
    const offset = <usize>p << 3;
    const x0 = v128.load(xs + offset), x1 = v128.load(xs + offset, 16);
    const y0 = v128.load(ys + offset), y1 = v128.load(ys + offset, 16);
    const z0 = v128.load(zs + offset), z1 = v128.load(zs + offset, 16);
    // dx = a0 + a1 x + a2 y + a3 z, left to right as in the reference.
    let dx0 = f64x2.add(f64x2.add(f64x2.add(ax0, f64x2.mul(ax1, x0)), f64x2.mul(ax2, y0)), f64x2.mul(ax3, z0));
    let dx1 = f64x2.add(f64x2.add(f64x2.add(ax0, f64x2.mul(ax1, x1)), f64x2.mul(ax2, y1)), f64x2.mul(ax3, z1));
    let dy0 = f64x2.add(f64x2.add(f64x2.add(ay0, f64x2.mul(ay1, x0)), f64x2.mul(ay2, y0)), f64x2.mul(ay3, z0));
    let dy1 = f64x2.add(f64x2.add(f64x2.add(ay0, f64x2.mul(ay1, x1)), f64x2.mul(ay2, y1)), f64x2.mul(ay3, z1));
    let dz0 = f64x2.add(f64x2.add(f64x2.add(az0, f64x2.mul(az1, x0)), f64x2.mul(az2, y0)), f64x2.mul(az3, z0));
    let dz1 = f64x2.add(f64x2.add(f64x2.add(az0, f64x2.mul(az1, x1)), f64x2.mul(az2, y1)), f64x2.mul(az3, z1));
    for (let c = table; c < tableEnd; c += 48) {
      const cx = v128.load64_splat(c), cy = v128.load64_splat(c, 8), cz = v128.load64_splat(c, 16);
      const wx = v128.load64_splat(c, 24), wy = v128.load64_splat(c, 32), wz = v128.load64_splat(c, 40);
      const ex0 = f64x2.sub(x0, cx), ey0 = f64x2.sub(y0, cy), ez0 = f64x2.sub(z0, cz);
      const ex1 = f64x2.sub(x1, cx), ey1 = f64x2.sub(y1, cy), ez1 = f64x2.sub(z1, cz);
      const r20 = f64x2.add(f64x2.add(f64x2.mul(ex0, ex0), f64x2.mul(ey0, ey0)), f64x2.mul(ez0, ez0));
      const r21 = f64x2.add(f64x2.add(f64x2.mul(ex1, ex1), f64x2.mul(ey1, ey1)), f64x2.mul(ez1, ez1));
      const r30 = f64x2.mul(r20, f64x2.sqrt(r20));
      const r31 = f64x2.mul(r21, f64x2.sqrt(r21));
      dx0 = f64x2.add(dx0, f64x2.mul(wx, r30)); dx1 = f64x2.add(dx1, f64x2.mul(wx, r31));
      dy0 = f64x2.add(dy0, f64x2.mul(wy, r30)); dy1 = f64x2.add(dy1, f64x2.mul(wy, r31));
      dz0 = f64x2.add(dz0, f64x2.mul(wz, r30)); dz1 = f64x2.add(dz1, f64x2.mul(wz, r31));
    }
    v128.store(xs + offset, f64x2.add(x0, dx0)); v128.store(xs + offset, f64x2.add(x1, dx1), 16);
    v128.store(ys + offset, f64x2.add(y0, dy0)); v128.store(ys + offset, f64x2.add(y1, dy1), 16);
    v128.store(zs + offset, f64x2.add(z0, dz0)); v128.store(zs + offset, f64x2.add(z1, dz1), 16);
  }
  for (let p = 0; p < count; p++) {
    unchecked(outPoints[3 * p] = <f32>unchecked(planeX[p]));
    unchecked(outPoints[3 * p + 1] = <f32>unchecked(planeY[p]));
    unchecked(outPoints[3 * p + 2] = <f32>unchecked(planeZ[p]));
  }
}
