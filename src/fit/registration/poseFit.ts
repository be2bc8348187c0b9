/** The pose step of registration: the joint rotations and the whole body's move that bring the
 * skinned model's vertices onto their targets, the shape held fixed. Damped Gauss–Newton
 * (Levenberg–Marquardt) over an analytic Jacobian of linear blend skinning, on the vertices that
 * have a target only, with a prior toward the rest pose and each local rotation held within a
 * range a standing person's joints reach.
 *
 * Parameters of one step: per joint a small rotation ω_j in world axes about the joint's posed
 * position, turning the joint and everything below it, and the body's translation. A vertex x
 * skinned by joints k (weights w_k, y_k = R_k x + t_k) then moves by Σ_k w_k ω_j × (y_k − P_j)
 * over every j that is k or one of k's ancestors, so the Jacobian needs no finite differences.
 * The update of joint j's local rotation follows from R_j = R_parent L_j: turning R_j by exp(ω)
 * in world axes is L_j ← exp(R_parentᵀ ω) L_j. */
import { axisAngleMatrix, jointCount, poseTransforms, type JointPose, type PoseTransforms, type SkinningRig } from '../../geometry/skinning';

export interface PoseFitSettings {
  /** Gauss–Newton steps (each accepted or damped more). */
  iterations: number;
  /** Weight of the prior toward the rest pose, m² per rad² per unit of target weight: with
   * 1e-4 a joint turned by 1 rad costs what all paired vertices 1 cm off would. */
  restPrior: number;
  /** Joints held closer to the rest pose, and their prior's weight (same units): the head,
   * neck, wrists and ankles turn on little data (a scan's soles and crown are holes, hands and
   * face are small), so a turn of theirs would otherwise take up what is the shape's. */
  stiffJoints: readonly string[];
  stiffPrior: number;
  /** Weight of the prior that keeps the body's height above the floor where it started, per
   * unit of target weight (1: a centimetre up costs what all paired vertices a centimetre off
   * would); 0 for a scan whose floor is not the soles' (a body part). */
  floorPrior: number;
  /** Every how-many-th paired vertex the step looks at: 57 parameters need far fewer than the
   * template's 13k vertices, and the step's cost is its vertices'. */
  vertexStride: number;
  /** Largest local rotation about each axis, radians. */
  maxAngle: number;
  /** Joints whose rotation about the vertical stays free of the prior and the range (the root:
   * the body may face any way). */
  freeTurnJoints: readonly number[];
}

/** ±45° per axis holds every joint of a standing person as scanners ask them to stand (arms
 * apart, feet apart) while keeping a limb from folding through the body onto stray pairs. */
export const DEFAULT_POSE_FIT: PoseFitSettings = {
  iterations: 3, restPrior: 1e-4, stiffJoints: ['neck', 'head', 'wrist.L', 'wrist.R', 'ankle.L', 'ankle.R'], stiffPrior: 1e-2,
  floorPrior: 1, vertexStride: 3, maxAngle: Math.PI / 4, freeTurnJoints: [0],
};

export interface PoseFitResult {
  pose: Required<JointPose> & { rotations: Float64Array };
  transforms: PoseTransforms;
  /** Σ w |x' − t|² before and after, m². */
  costBefore: number;
  cost: number;
}

/** Rotation matrix (row-major) to axis-angle. */
export function matrixAxisAngle(m: ArrayLike<number>): [number, number, number] {
  const trace = m[0] + m[4] + m[8];
  const cos = Math.min(1, Math.max(-1, (trace - 1) / 2));
  const angle = Math.acos(cos);
  const rx = m[7] - m[5], ry = m[2] - m[6], rz = m[3] - m[1];
  if (angle < 1e-7) return [rx / 2, ry / 2, rz / 2];
  if (Math.PI - angle > 1e-4) {
    const s = angle / (2 * Math.sin(angle));
    return [s * rx, s * ry, s * rz];
  }
  // Near π the antisymmetric part vanishes: the axis from the symmetric part's largest column.
  const xx = Math.sqrt(Math.max(0, (m[0] + 1) / 2)), yy = Math.sqrt(Math.max(0, (m[4] + 1) / 2)), zz = Math.sqrt(Math.max(0, (m[8] + 1) / 2));
  let axis: [number, number, number];
  if (xx >= yy && xx >= zz) axis = [xx, (m[1] + m[3]) / (4 * xx), (m[2] + m[6]) / (4 * xx)];
  else if (yy >= zz) axis = [(m[1] + m[3]) / (4 * yy), yy, (m[5] + m[7]) / (4 * yy)];
  else axis = [(m[2] + m[6]) / (4 * zz), (m[5] + m[7]) / (4 * zz), zz];
  const n = Math.hypot(...axis);
  return [angle * axis[0] / n, angle * axis[1] / n, angle * axis[2] / n];
}

function multiply3(a: ArrayLike<number>, b: ArrayLike<number>): Float64Array {
  const out = new Float64Array(9);
  for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) out[3 * r + c] = a[3 * r] * b[c] + a[3 * r + 1] * b[3 + c] + a[3 * r + 2] * b[6 + c];
  return out;
}

/** Cholesky solve of a dense symmetric positive definite system (n × n, row-major) in place of b;
 * false when it is not positive definite. */
export function solveDense(a: Float64Array, b: Float64Array, n: number): boolean {
  const l = new Float64Array(n * n);
  for (let i = 0; i < n; i++) {
    for (let j = 0; j <= i; j++) {
      let s = a[i * n + j];
      for (let k = 0; k < j; k++) s -= l[i * n + k] * l[j * n + k];
      if (i === j) {
        if (!(s > 0)) return false;
        l[i * n + i] = Math.sqrt(s);
      } else l[i * n + j] = s / l[j * n + j];
    }
  }
  for (let i = 0; i < n; i++) {
    let s = b[i];
    for (let k = 0; k < i; k++) s -= l[i * n + k] * b[k];
    b[i] = s / l[i * n + i];
  }
  for (let i = n - 1; i >= 0; i--) {
    let s = b[i];
    for (let k = i + 1; k < n; k++) s -= l[k * n + i] * b[k];
    b[i] = s / l[i * n + i];
  }
  return true;
}

/** Each joint's chain: itself and its ancestors up to the root. */
function chains(parents: Int32Array): number[][] {
  return Array.from(parents, (_, j) => {
    const chain: number[] = [];
    for (let k = j; k >= 0; k = parents[k]) chain.push(k);
    return chain;
  });
}

interface Linearization {
  cost: number;
  hessian: Float64Array;
  gradient: Float64Array;
}

/** The weighted cost Σ w |x' − t|² of a pose's transforms (posed vertices with a weight only). */
function poseCost(rig: SkinningRig, transforms: PoseTransforms, rest: Float32Array, targets: Float32Array, weights: Float32Array,
  active: Int32Array): number {
  const k = rig.influences;
  let cost = 0;
  for (const v of active) {
    let px = 0, py = 0, pz = 0, sum = 0;
    const x = rest[3 * v], y = rest[3 * v + 1], z = rest[3 * v + 2];
    for (let i = 0; i < k; i++) {
      const w = rig.vertexWeights[k * v + i];
      if (w === 0) continue;
      const o = 12 * rig.vertexJoints[k * v + i];
      sum += w;
      px += w * (transforms[o] * x + transforms[o + 1] * y + transforms[o + 2] * z + transforms[o + 3]);
      py += w * (transforms[o + 4] * x + transforms[o + 5] * y + transforms[o + 6] * z + transforms[o + 7]);
      pz += w * (transforms[o + 8] * x + transforms[o + 9] * y + transforms[o + 10] * z + transforms[o + 11]);
    }
    const dx = px / sum - targets[3 * v], dy = py / sum - targets[3 * v + 1], dz = pz / sum - targets[3 * v + 2];
    cost += weights[v] * (dx * dx + dy * dy + dz * dz);
  }
  return cost;
}

function linearize(rig: SkinningRig, transforms: PoseTransforms, restJoints: ArrayLike<number>, rest: Float32Array,
  targets: Float32Array, weights: Float32Array, active: Int32Array, jointChains: number[][]): Linearization {
  const joints = jointCount(rig);
  const n = 3 * joints + 3;
  const hessian = new Float64Array(n * n);
  const gradient = new Float64Array(n);
  const posedJoint = new Float64Array(3 * joints);
  for (let j = 0; j < joints; j++) {
    const o = 12 * j, x = restJoints[3 * j], y = restJoints[3 * j + 1], z = restJoints[3 * j + 2];
    posedJoint[3 * j] = transforms[o] * x + transforms[o + 1] * y + transforms[o + 2] * z + transforms[o + 3];
    posedJoint[3 * j + 1] = transforms[o + 4] * x + transforms[o + 5] * y + transforms[o + 6] * z + transforms[o + 7];
    posedJoint[3 * j + 2] = transforms[o + 8] * x + transforms[o + 9] * y + transforms[o + 10] * z + transforms[o + 11];
  }
  const k = rig.influences;
  // Per vertex: u_j = Σ over influences k below j of w_k (y_k − P_j), for each joint j touched.
  const u = new Float64Array(3 * joints);
  const touched = new Uint8Array(joints);
  const list: number[] = [];
  const y = new Float64Array(3 * k);
  let cost = 0;
  for (const v of active) {
    const w = weights[v];
    const x0 = rest[3 * v], x1 = rest[3 * v + 1], x2 = rest[3 * v + 2];
    let sum = 0;
    for (let i = 0; i < k; i++) sum += rig.vertexWeights[k * v + i];
    let px = 0, py = 0, pz = 0;
    for (let i = 0; i < k; i++) {
      const o = 12 * rig.vertexJoints[k * v + i];
      y[3 * i] = transforms[o] * x0 + transforms[o + 1] * x1 + transforms[o + 2] * x2 + transforms[o + 3];
      y[3 * i + 1] = transforms[o + 4] * x0 + transforms[o + 5] * x1 + transforms[o + 6] * x2 + transforms[o + 7];
      y[3 * i + 2] = transforms[o + 8] * x0 + transforms[o + 9] * x1 + transforms[o + 10] * x2 + transforms[o + 11];
      const b = rig.vertexWeights[k * v + i] / sum;
      px += b * y[3 * i]; py += b * y[3 * i + 1]; pz += b * y[3 * i + 2];
    }
    const r0 = px - targets[3 * v], r1 = py - targets[3 * v + 1], r2 = pz - targets[3 * v + 2];
    cost += w * (r0 * r0 + r1 * r1 + r2 * r2);
    list.length = 0;
    for (let i = 0; i < k; i++) {
      const b = rig.vertexWeights[k * v + i] / sum;
      if (b === 0) continue;
      for (const j of jointChains[rig.vertexJoints[k * v + i]]) {
        if (!touched[j]) { touched[j] = 1; list.push(j); u[3 * j] = 0; u[3 * j + 1] = 0; u[3 * j + 2] = 0; }
        u[3 * j] += b * (y[3 * i] - posedJoint[3 * j]);
        u[3 * j + 1] += b * (y[3 * i + 1] - posedJoint[3 * j + 1]);
        u[3 * j + 2] += b * (y[3 * i + 2] - posedJoint[3 * j + 2]);
      }
    }
    // Block of joint j: δx = ω_j × u_j = −[u_j]× ω_j; of the translation: the identity.
    // Jᵀ r for block j: (−[u]×)ᵀ r = [u]× r = u × r.
    const blocks = list.length;
    for (let a = 0; a < blocks; a++) {
      const ja = list[a], ax = u[3 * ja], ay = u[3 * ja + 1], az = u[3 * ja + 2];
      gradient[3 * ja] += w * (ay * r2 - az * r1);
      gradient[3 * ja + 1] += w * (az * r0 - ax * r2);
      gradient[3 * ja + 2] += w * (ax * r1 - ay * r0);
      for (let c = 0; c < blocks; c++) {
        const jc = list[c];
        if (jc < ja) continue;
        const bx = u[3 * jc], by = u[3 * jc + 1], bz = u[3 * jc + 2];
        // (−[a]×)ᵀ(−[b]×) = [a]×ᵀ[b]× = (a·b) I − b aᵀ
        const dot = ax * bx + ay * by + az * bz;
        const av = [ax, ay, az], bv = [bx, by, bz];
        for (let r = 0; r < 3; r++) {
          for (let s = 0; s < 3; s++) {
            hessian[(3 * ja + r) * n + 3 * jc + s] += w * ((r === s ? dot : 0) - bv[r] * av[s]);
          }
        }
      }
      // Cross block with the translation: (−[a]×)ᵀ I = [a]×.
      const t = 3 * joints;
      const cross = [0, -az, ay, az, 0, -ax, -ay, ax, 0];
      for (let r = 0; r < 3; r++) for (let s = 0; s < 3; s++) hessian[(3 * ja + r) * n + t + s] += w * cross[3 * r + s];
    }
    const t = 3 * joints;
    for (let r = 0; r < 3; r++) hessian[(t + r) * n + t + r] += w;
    gradient[t] += w * r0; gradient[t + 1] += w * r1; gradient[t + 2] += w * r2;
    for (const j of list) touched[j] = 0;
  }
  // Only the upper blocks were summed: mirror them.
  for (let i = 0; i < n; i++) for (let j = i + 1; j < n; j++) hessian[j * n + i] = hessian[i * n + j];
  return { cost, hessian, gradient };
}

function clampRotation(r: [number, number, number], limit: number, freeTurn: boolean): [number, number, number] {
  return [
    Math.max(-limit, Math.min(limit, r[0])),
    Math.max(-limit, Math.min(limit, r[1])),
    freeTurn ? r[2] : Math.max(-limit, Math.min(limit, r[2])),
  ];
}

/** Fits the pose to per-vertex targets (3V, the scan's frame) with weights (V, 0 = no target)
 * from `start`, the rest skin and its joints fixed. */
export function fitPose(rig: SkinningRig, rest: Float32Array, restJoints: ArrayLike<number>, start: JointPose,
  targets: Float32Array, weights: Float32Array, settings: PoseFitSettings = DEFAULT_POSE_FIT): PoseFitResult {
  const joints = jointCount(rig);
  const n = 3 * joints + 3;
  const activeList: number[] = [];
  let weightSum = 0;
  const stride = Math.max(1, Math.floor(settings.vertexStride));
  for (let v = 0, seen = 0; v < weights.length; v++) {
    if (!(weights[v] > 0)) continue;
    if (seen++ % stride === 0) { activeList.push(v); weightSum += weights[v]; }
  }
  const active = Int32Array.from(activeList);
  let pose = { rotations: Float64Array.from(start.rotations), translation: [...(start.translation ?? [0, 0, 0])] as [number, number, number] };
  let transforms = poseTransforms(rig.parents, restJoints, pose);
  const priors = Float64Array.from(rig.jointNames,
    (name) => (settings.stiffJoints.includes(name) ? settings.stiffPrior : settings.restPrior) * weightSum);
  const free = new Set(settings.freeTurnJoints);
  const floorZ = pose.translation[2];
  const floorPrior = settings.floorPrior * weightSum;
  const priorCost = (rotations: Float64Array, translation: readonly number[]): number => {
    let c = floorPrior * (translation[2] - floorZ) ** 2;
    for (let j = 0; j < joints; j++) {
      c += priors[j] * (rotations[3 * j] ** 2 + rotations[3 * j + 1] ** 2 + (free.has(j) ? 0 : rotations[3 * j + 2] ** 2));
    }
    return c;
  };
  const costBefore = poseCost(rig, transforms, rest, targets, weights, active);
  if (active.length === 0) return { pose, transforms, costBefore, cost: costBefore };
  let cost = costBefore + priorCost(pose.rotations, pose.translation);
  const jointChains = chains(rig.parents);
  let damping = 1e-3;
  for (let iteration = 0; iteration < settings.iterations; iteration++) {
    const lin = linearize(rig, transforms, restJoints, rest, targets, weights, active, jointChains);
    // World rotation of each joint's parent, to carry the prior (on local rotations) over.
    const parentWorld: Float64Array[] = Array.from(rig.parents, (p) => {
      if (p < 0) return Float64Array.of(1, 0, 0, 0, 1, 0, 0, 0, 1);
      const o = 12 * p;
      return Float64Array.of(transforms[o], transforms[o + 1], transforms[o + 2], transforms[o + 4], transforms[o + 5],
        transforms[o + 6], transforms[o + 8], transforms[o + 9], transforms[o + 10]);
    });
    // Prior μ |r_j + Qᵀω|² linearized with Q the parent's rotation (δr ≈ R_pᵀ ω for small r).
    for (let j = 0; j < joints; j++) {
      const q = parentWorld[j], r = pose.rotations, prior = priors[j];
      for (let a = 0; a < 3; a++) {
        if (a === 2 && free.has(j)) continue;
        // Row a of R_pᵀ is column a of R_p: δr_a = Σ_s q[3s + a] ω_s.
        const col = [q[a], q[3 + a], q[6 + a]];
        for (let s = 0; s < 3; s++) {
          lin.gradient[3 * j + s] += prior * col[s] * r[3 * j + a];
          for (let c = 0; c < 3; c++) lin.hessian[(3 * j + s) * n + 3 * j + c] += prior * col[s] * col[c];
        }
      }
    }
    {
      const t = 3 * joints + 2;
      lin.gradient[t] += floorPrior * (pose.translation[2] - floorZ);
      lin.hessian[t * n + t] += floorPrior;
    }
    let accepted = false;
    for (let attempt = 0; attempt < 6 && !accepted; attempt++) {
      const system = lin.hessian.slice();
      for (let i = 0; i < n; i++) system[i * n + i] += damping * (lin.hessian[i * n + i] + 1e-9 * weightSum);
      const step = lin.gradient.map((g) => -g);
      if (!solveDense(system, step, n)) { damping *= 10; continue; }
      const rotations = new Float64Array(3 * joints);
      for (let j = 0; j < joints; j++) {
        const q = parentWorld[j];
        const w = [step[3 * j], step[3 * j + 1], step[3 * j + 2]];
        // exp(R_pᵀ ω) L_j
        const local = [q[0] * w[0] + q[3] * w[1] + q[6] * w[2], q[1] * w[0] + q[4] * w[1] + q[7] * w[2], q[2] * w[0] + q[5] * w[1] + q[8] * w[2]];
        const turned = multiply3(axisAngleMatrix(local[0], local[1], local[2]),
          axisAngleMatrix(pose.rotations[3 * j], pose.rotations[3 * j + 1], pose.rotations[3 * j + 2]));
        const r = clampRotation(matrixAxisAngle(turned), settings.maxAngle, free.has(j));
        rotations.set(r, 3 * j);
      }
      const t = 3 * joints;
      const candidate = { rotations, translation: [pose.translation[0] + step[t], pose.translation[1] + step[t + 1],
        pose.translation[2] + step[t + 2]] as [number, number, number] };
      const candidateTransforms = poseTransforms(rig.parents, restJoints, candidate);
      const candidateCost = poseCost(rig, candidateTransforms, rest, targets, weights, active) + priorCost(rotations, candidate.translation);
      if (candidateCost < cost) {
        pose = candidate;
        transforms = candidateTransforms;
        cost = candidateCost;
        damping = Math.max(1e-6, damping / 3);
        accepted = true;
      } else damping *= 10;
    }
    if (!accepted) break;
  }
  return { pose, transforms, costBefore, cost: poseCost(rig, transforms, rest, targets, weights, active) };
}
