/** Raw-like scans made from a known body for the registration tests: posed by the rig, resampled
 * to a topology of its own (random points on its triangles, or a jittered subdivision), soles
 * cut away, noise, stray points, turned and moved a little on the floor; and things that are
 * not a whole body (a ball, a chair, parts of a body). Every draw from a fixed seed. */
import { blendSkin, poseTransforms, regressJoints, type SkinningRig } from '../../src/geometry/skinning';
import type { PlacedScan } from '../../src/fit/registration/registrationTypes';

export function random(seed: number): () => number {
  let state = seed >>> 0 || 1;
  return () => {
    state = (Math.imul(state, 1664525) + 1013904223) >>> 0;
    return state / 4294967296;
  };
}

function gaussian(next: () => number): number {
  return Math.sqrt(-2 * Math.log(1 - next())) * Math.cos(2 * Math.PI * next());
}

/** The test pose: arms 15° up from the rest A-pose, elbows bent 10°, feet apart (hips 5° out). */
export function testPose(rig: SkinningRig): Float64Array {
  const rotations = new Float64Array(3 * rig.parents.length);
  const set = (name: string, axis: number, degrees: number): void => {
    const j = rig.jointNames.indexOf(name);
    if (j < 0) throw new Error(`the rig has no joint ${name}`);
    rotations[3 * j + axis] = (degrees * Math.PI) / 180;
  };
  // About the front-to-back axis (y): the left side (+x) lifts for a negative angle.
  set('shoulder.L', 1, -15);
  set('shoulder.R', 1, 15);
  set('elbow.L', 0, 10);
  set('elbow.R', 0, 10);
  set('hip.L', 1, -5);
  set('hip.R', 1, 5);
  return rotations;
}

export interface PosedBody {
  posed: Float32Array;
  joints: Float64Array;
  transforms: Float64Array;
}

export function poseBody(rig: SkinningRig, rest: Float32Array, rotations: Float64Array): PosedBody {
  const joints = regressJoints(rig, rest);
  const transforms = poseTransforms(rig.parents, joints, { rotations });
  const posed = blendSkin(rig, transforms, rest, new Float32Array(rest.length)) as Float32Array;
  return { posed, joints, transforms };
}

/** The placed frame's moves: turned about z by `degrees`, moved by (dx, dy) on the floor. */
function turnAndMove(points: Float32Array, degrees: number, dx: number, dy: number): void {
  const c = Math.cos((degrees * Math.PI) / 180), s = Math.sin((degrees * Math.PI) / 180);
  for (let i = 0; i < points.length; i += 3) {
    const x = points[i], y = points[i + 1];
    points[i] = c * x - s * y + dx;
    points[i + 1] = s * x + c * y + dy;
  }
}

export interface ScanOptions {
  seed: number;
  kind: 'cloud' | 'mesh';
  /** Points of a cloud. */
  points?: number;
  noiseM?: number;
  /** Height above the lowest point below which the surface is cut away (the soles), m. */
  soleCutM?: number;
  strayPoints?: number;
  turnDegrees?: number;
  move?: [number, number];
}

function triangleArea(p: Float32Array, a: number, b: number, c: number): number {
  const ux = p[3 * b] - p[3 * a], uy = p[3 * b + 1] - p[3 * a + 1], uz = p[3 * b + 2] - p[3 * a + 2];
  const vx = p[3 * c] - p[3 * a], vy = p[3 * c + 1] - p[3 * a + 1], vz = p[3 * c + 2] - p[3 * a + 2];
  return 0.5 * Math.hypot(uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx);
}

/** A raw-like scan of a posed skin with the template's faces. */
export function rawScan(skin: Float32Array, faces: Uint32Array, options: ScanOptions): PlacedScan {
  const next = random(options.seed);
  const noise = options.noiseM ?? 0.001;
  let lowest = Infinity;
  for (let i = 2; i < skin.length; i += 3) lowest = Math.min(lowest, skin[i]);
  const cut = lowest + (options.soleCutM ?? 0.012);
  const out: number[] = [];
  let outFaces: number[] | null = null;
  const jitter = (x: number): number => x + noise * gaussian(next);
  if (options.kind === 'cloud') {
    const count = options.points ?? 60_000;
    const areas = new Float64Array(faces.length / 3);
    let total = 0;
    for (let f = 0; f < areas.length; f++) { total += triangleArea(skin, faces[3 * f], faces[3 * f + 1], faces[3 * f + 2]); areas[f] = total; }
    for (let i = 0; i < count; i++) {
      const pick = next() * total;
      let lo = 0, hi = areas.length - 1;
      while (lo < hi) { const mid = (lo + hi) >> 1; if (areas[mid] < pick) lo = mid + 1; else hi = mid; }
      let u = next(), v = next();
      if (u + v > 1) { u = 1 - u; v = 1 - v; }
      const a = 3 * faces[3 * lo], b = 3 * faces[3 * lo + 1], c = 3 * faces[3 * lo + 2];
      const p = [0, 1, 2].map((k) => (1 - u - v) * skin[a + k] + u * skin[b + k] + v * skin[c + k]);
      if (p[2] < cut) continue;
      out.push(jitter(p[0]), jitter(p[1]), jitter(p[2]));
    }
  } else {
    // Each triangle into four by its edges' midpoints (shared along an edge), every vertex moved
    // by the noise: a mesh of its own topology over the same surface.
    const vertexCount = skin.length / 3;
    const midpoints = new Map<number, number>();
    const positions: number[] = Array.from(skin);
    const midpoint = (a: number, b: number): number => {
      const key = a < b ? a * vertexCount + b : b * vertexCount + a;
      const known = midpoints.get(key);
      if (known !== undefined) return known;
      const index = positions.length / 3;
      positions.push((skin[3 * a] + skin[3 * b]) / 2, (skin[3 * a + 1] + skin[3 * b + 1]) / 2, (skin[3 * a + 2] + skin[3 * b + 2]) / 2);
      midpoints.set(key, index);
      return index;
    };
    const fine: number[] = [];
    for (let f = 0; f < faces.length; f += 3) {
      const [a, b, c] = [faces[f], faces[f + 1], faces[f + 2]];
      const ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      fine.push(a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca);
    }
    const keep = new Int32Array(positions.length / 3).fill(-1);
    for (let v = 0; v < keep.length; v++) {
      if (positions[3 * v + 2] < cut) continue;
      keep[v] = out.length / 3;
      out.push(jitter(positions[3 * v]), jitter(positions[3 * v + 1]), jitter(positions[3 * v + 2]));
    }
    outFaces = [];
    for (let f = 0; f < fine.length; f += 3) {
      const k = [keep[fine[f]], keep[fine[f + 1]], keep[fine[f + 2]]];
      if (k.some((x) => x < 0)) continue;
      outFaces.push(...k);
    }
  }
  // Stray points: a patch of floor around the feet and a few loose points in the air.
  const strays = options.strayPoints ?? 300;
  for (let i = 0; i < strays; i++) {
    if (i % 3 === 2) out.push(-0.8 + 1.6 * next(), -0.8 + 1.6 * next(), 2 * next());
    else out.push(-0.5 + next(), -0.5 + next(), lowest + 0.001 * gaussian(next));
  }
  const points = Float32Array.from(out);
  turnAndMove(points, options.turnDegrees ?? 4, ...(options.move ?? [0.03, -0.02]));
  return { points, faces: outFaces ? Uint32Array.from(outFaces) : null };
}

/** Only the part of a scan between two heights (a torso alone, the legs), its lowest point put
 * on the floor as the placement does. */
export function heightBand(scan: PlacedScan, low: number, high: number): PlacedScan {
  const keep = new Int32Array(scan.points.length / 3).fill(-1);
  const out: number[] = [];
  for (let v = 0; v < keep.length; v++) {
    const z = scan.points[3 * v + 2];
    if (z < low || z > high) continue;
    keep[v] = out.length / 3;
    out.push(scan.points[3 * v], scan.points[3 * v + 1], z);
  }
  let floor = Infinity;
  for (let i = 2; i < out.length; i += 3) floor = Math.min(floor, out[i]);
  for (let i = 2; i < out.length; i += 3) out[i] -= floor;
  let faces: Uint32Array | null = null;
  if (scan.faces) {
    const kept: number[] = [];
    for (let f = 0; f < scan.faces.length; f += 3) {
      const k = [keep[scan.faces[f]], keep[scan.faces[f + 1]], keep[scan.faces[f + 2]]];
      if (k.every((x) => x >= 0)) kept.push(...k);
    }
    faces = Uint32Array.from(kept);
  }
  return { points: Float32Array.from(out), faces };
}

/** A ball of a body's size standing on the floor, as a point cloud. */
export function ball(seed: number, diameter: number, count: number): PlacedScan {
  const next = random(seed);
  const out = new Float32Array(3 * count);
  for (let i = 0; i < count; i++) {
    const z = 2 * next() - 1, phi = 2 * Math.PI * next(), r = Math.sqrt(1 - z * z);
    out[3 * i] = (diameter / 2) * r * Math.cos(phi);
    out[3 * i + 1] = (diameter / 2) * r * Math.sin(phi);
    out[3 * i + 2] = (diameter / 2) * (1 + z);
  }
  return { points: out, faces: null };
}

/** A chair as a point cloud: four legs, a seat at 45 cm, a back up to 95 cm (points on boxes). */
export function chair(seed: number, count: number): PlacedScan {
  const next = random(seed);
  // Boxes: [x0, x1, y0, y1, z0, z1], the chair facing −y.
  const boxes = [
    [-0.22, -0.18, -0.22, -0.18, 0, 0.43], [0.18, 0.22, -0.22, -0.18, 0, 0.43],
    [-0.22, -0.18, 0.18, 0.22, 0, 0.43], [0.18, 0.22, 0.18, 0.22, 0, 0.43],
    [-0.22, 0.22, -0.22, 0.22, 0.43, 0.47], [-0.22, 0.22, 0.18, 0.22, 0.47, 0.95],
  ];
  const areas = boxes.map(([x0, x1, y0, y1, z0, z1]) => 2 * ((x1 - x0) * (y1 - y0) + (x1 - x0) * (z1 - z0) + (y1 - y0) * (z1 - z0)));
  const total = areas.reduce((a, b) => a + b, 0);
  const out = new Float32Array(3 * count);
  for (let i = 0; i < count; i++) {
    let pick = next() * total, b = 0;
    while (pick > areas[b] && b < boxes.length - 1) pick -= areas[b++];
    const [x0, x1, y0, y1, z0, z1] = boxes[b];
    const p = [x0 + (x1 - x0) * next(), y0 + (y1 - y0) * next(), z0 + (z1 - z0) * next()];
    // Onto one of the box's faces.
    const axis = Math.floor(3 * next()), side = next() < 0.5;
    p[axis] = [side ? x0 : x1, side ? y0 : y1, side ? z0 : z1][axis];
    out.set(p, 3 * i);
  }
  return { points: out, faces: null };
}
