/** Linear blend skinning over the bundle's rig (rig.json, training/export/rig.py): the joints of
 * any skin by the rig's regressor, forward kinematics of per-joint rotations along the joint
 * hierarchy, the skinning of skin and wrap vertices (one triangulation, one set of weights),
 * the rigid posing of bone vertices by their joint, and the way back from a pose to the rest.
 *
 * Convention (the same as the Python side): a joint's rotation is an axis-angle vector in
 * radians, in the rest pose's world axes, about the joint, and acts after its parent's. Joint j
 * gets the transform x ↦ R_j (x − J_j) + P_j, with R_j the product of the rotations from the root
 * down to j and P_j where j's parent's transform takes J_j (the root's: J_0 plus the
 * translation). A vertex blends its joints' transforms by its weights. */

export type Points = Float32Array | Float64Array;

/** The rig as typed arrays (src/model/rig.ts reads it from the bundle). */
export interface SkinningRig {
  jointNames: readonly string[];
  /** Per joint its parent joint, −1 for the root; a parent comes before its children. */
  parents: Int32Array;
  /** Joints per vertex. */
  influences: number;
  /** V·influences joint ids and weights (each vertex's sum to 1). */
  vertexJoints: Uint8Array;
  vertexWeights: Float32Array;
  /** Joint j = Σ weights[k] · skin[vertices[k]] for k in offsets[j] … offsets[j + 1] − 1. */
  regressorOffsets: Int32Array;
  regressorVertices: Int32Array;
  regressorWeights: Float32Array;
  /** The joint each high-resolution bone vertex follows rigidly. */
  boneJoints: Uint8Array;
}

export interface JointPose {
  /** 3 per joint: axis-angle in radians (length = angle). */
  rotations: ArrayLike<number>;
  /** The whole body's move in meters (default none). */
  translation?: readonly [number, number, number];
}

/** Per joint a 3 × 4 row-major [R | t] (12 numbers): rest x ↦ R x + t. */
export type PoseTransforms = Float64Array;

export function jointCount(rig: SkinningRig): number {
  return rig.parents.length;
}

export function vertexCount(rig: SkinningRig): number {
  return rig.vertexJoints.length / rig.influences;
}

function requireLength(what: string, points: ArrayLike<number>, count: number, of: string): void {
  if (points.length !== 3 * count) {
    throw new RangeError(`${what} has ${points.length / 3} points, ${of} ${count}`);
  }
}

/** The rig's joints (3J, meters) of a skin (3V) in its own frame, by the regressor. */
export function regressJoints(rig: SkinningRig, skin: Points): Float64Array {
  requireLength('the skin', skin, vertexCount(rig), 'the rig expects');
  const joints = new Float64Array(3 * jointCount(rig));
  for (let j = 0; j < jointCount(rig); j++) {
    let x = 0, y = 0, z = 0;
    for (let k = rig.regressorOffsets[j]; k < rig.regressorOffsets[j + 1]; k++) {
      const v = 3 * rig.regressorVertices[k], w = rig.regressorWeights[k];
      x += w * skin[v];
      y += w * skin[v + 1];
      z += w * skin[v + 2];
    }
    joints[3 * j] = x;
    joints[3 * j + 1] = y;
    joints[3 * j + 2] = z;
  }
  return joints;
}

/** Rodrigues' formula: the row-major 3 × 3 rotation of an axis-angle vector. */
export function axisAngleMatrix(ax: number, ay: number, az: number): Float64Array {
  const angle = Math.hypot(ax, ay, az);
  if (angle === 0) return Float64Array.of(1, 0, 0, 0, 1, 0, 0, 0, 1);
  const x = ax / angle, y = ay / angle, z = az / angle;
  const s = Math.sin(angle), c = Math.cos(angle), t = 1 - c;
  return Float64Array.of(
    c + t * x * x, t * x * y - s * z, t * x * z + s * y,
    t * x * y + s * z, c + t * y * y, t * y * z - s * x,
    t * x * z - s * y, t * y * z + s * x, c + t * z * z,
  );
}

/** Forward kinematics: each joint's transform for a pose about the given rest joints (3J). */
export function poseTransforms(parents: Int32Array, restJoints: ArrayLike<number>, pose: JointPose): PoseTransforms {
  const count = parents.length;
  requireLength('the rest joints', restJoints, count, 'the rig has joints:');
  if (pose.rotations.length !== 3 * count) {
    throw new RangeError(`the pose has ${pose.rotations.length / 3} rotations, the rig ${count} joints`);
  }
  const [tx, ty, tz] = pose.translation ?? [0, 0, 0];
  const out = new Float64Array(12 * count);
  for (let j = 0; j < count; j++) {
    const local = axisAngleMatrix(pose.rotations[3 * j], pose.rotations[3 * j + 1], pose.rotations[3 * j + 2]);
    const parent = parents[j];
    if (parent >= j) throw new RangeError(`joint ${j} lists parent ${parent}, which does not come before it`);
    const jx = restJoints[3 * j], jy = restJoints[3 * j + 1], jz = restJoints[3 * j + 2];
    const world = new Float64Array(9);
    let px: number, py: number, pz: number;
    if (parent < 0) {
      world.set(local);
      px = jx + tx; py = jy + ty; pz = jz + tz;
    } else {
      const p = 12 * parent;
      for (let r = 0; r < 3; r++) {
        for (let c = 0; c < 3; c++) {
          world[3 * r + c] = out[p + 4 * r] * local[c] + out[p + 4 * r + 1] * local[3 + c] + out[p + 4 * r + 2] * local[6 + c];
        }
      }
      px = out[p] * jx + out[p + 1] * jy + out[p + 2] * jz + out[p + 3];
      py = out[p + 4] * jx + out[p + 5] * jy + out[p + 6] * jz + out[p + 7];
      pz = out[p + 8] * jx + out[p + 9] * jy + out[p + 10] * jz + out[p + 11];
    }
    const o = 12 * j, posed = [px, py, pz];
    for (let r = 0; r < 3; r++) {
      out[o + 4 * r] = world[3 * r];
      out[o + 4 * r + 1] = world[3 * r + 1];
      out[o + 4 * r + 2] = world[3 * r + 2];
      out[o + 4 * r + 3] = posed[r] - (world[3 * r] * jx + world[3 * r + 1] * jy + world[3 * r + 2] * jz);
    }
  }
  return out;
}

/** The blended [R | t] (12 numbers) of vertex v into `m`, divided by the weights' sum: stored as
 * float32 they sum to 1 only within 1e-7, which would scale a vertex that no pose moves by that
 * much (1e-8 m at the knee). */
function blendedTransform(rig: SkinningRig, transforms: PoseTransforms, v: number, m: Float64Array): void {
  m.fill(0);
  const k = rig.influences;
  let sum = 0;
  for (let i = 0; i < k; i++) {
    const w = rig.vertexWeights[k * v + i];
    if (w === 0) continue;
    sum += w;
    const o = 12 * rig.vertexJoints[k * v + i];
    for (let e = 0; e < 12; e++) m[e] += w * transforms[o + e];
  }
  for (let e = 0; e < 12; e++) m[e] /= sum;
}

function output(out: Points | undefined, length: number): Points {
  if (out === undefined) return new Float64Array(length);
  if (out.length !== length) throw new RangeError(`the output holds ${out.length / 3} points, not ${length / 3}`);
  return out;
}

/** Linear blend skinning of a skin or wrap (3V, the rig's triangulation) by a pose's transforms. */
export function blendSkin(rig: SkinningRig, transforms: PoseTransforms, rest: Points, out?: Points): Points {
  requireLength('the mesh', rest, vertexCount(rig), 'the rig expects');
  const posed = output(out, rest.length);
  const m = new Float64Array(12);
  for (let v = 0; v < rest.length / 3; v++) {
    blendedTransform(rig, transforms, v, m);
    const x = rest[3 * v], y = rest[3 * v + 1], z = rest[3 * v + 2];
    posed[3 * v] = m[0] * x + m[1] * y + m[2] * z + m[3];
    posed[3 * v + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
    posed[3 * v + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
  }
  return posed;
}

/** A posed skin or wrap back to its rest, for the pose it was posed by: each vertex's blended
 * transform inverted (exact up to rounding while the blend stays invertible). */
export function unblendSkin(rig: SkinningRig, transforms: PoseTransforms, posed: Points, out?: Points): Points {
  requireLength('the mesh', posed, vertexCount(rig), 'the rig expects');
  const rest = output(out, posed.length);
  const m = new Float64Array(12);
  for (let v = 0; v < posed.length / 3; v++) {
    blendedTransform(rig, transforms, v, m);
    const x = posed[3 * v] - m[3], y = posed[3 * v + 1] - m[7], z = posed[3 * v + 2] - m[11];
    const c00 = m[5] * m[10] - m[6] * m[9], c01 = m[2] * m[9] - m[1] * m[10], c02 = m[1] * m[6] - m[2] * m[5];
    const c10 = m[6] * m[8] - m[4] * m[10], c11 = m[0] * m[10] - m[2] * m[8], c12 = m[2] * m[4] - m[0] * m[6];
    const c20 = m[4] * m[9] - m[5] * m[8], c21 = m[1] * m[8] - m[0] * m[9], c22 = m[0] * m[5] - m[1] * m[4];
    const det = m[0] * c00 + m[1] * c10 + m[2] * c20;
    if (!(Math.abs(det) > 1e-12)) throw new RangeError(`vertex ${v}: its blended transform cannot be inverted`);
    rest[3 * v] = (c00 * x + c01 * y + c02 * z) / det;
    rest[3 * v + 1] = (c10 * x + c11 * y + c12 * z) / det;
    rest[3 * v + 2] = (c20 * x + c21 * y + c22 * z) / det;
  }
  return rest;
}

/** Bone vertices (3P) moved rigidly with their joint. */
export function poseBones(rig: SkinningRig, transforms: PoseTransforms, rest: Points, out?: Points): Points {
  requireLength('the bones', rest, rig.boneJoints.length, 'the rig expects');
  const posed = output(out, rest.length);
  for (let p = 0; p < rest.length / 3; p++) {
    const o = 12 * rig.boneJoints[p], x = rest[3 * p], y = rest[3 * p + 1], z = rest[3 * p + 2];
    posed[3 * p] = transforms[o] * x + transforms[o + 1] * y + transforms[o + 2] * z + transforms[o + 3];
    posed[3 * p + 1] = transforms[o + 4] * x + transforms[o + 5] * y + transforms[o + 6] * z + transforms[o + 7];
    posed[3 * p + 2] = transforms[o + 8] * x + transforms[o + 9] * y + transforms[o + 10] * z + transforms[o + 11];
  }
  return posed;
}

/** Posed bone vertices back to the rest: each joint's rotation is orthonormal, R⁻¹ = Rᵀ. */
export function unposeBones(rig: SkinningRig, transforms: PoseTransforms, posed: Points, out?: Points): Points {
  requireLength('the bones', posed, rig.boneJoints.length, 'the rig expects');
  const rest = output(out, posed.length);
  for (let p = 0; p < posed.length / 3; p++) {
    const o = 12 * rig.boneJoints[p];
    const x = posed[3 * p] - transforms[o + 3], y = posed[3 * p + 1] - transforms[o + 7], z = posed[3 * p + 2] - transforms[o + 11];
    rest[3 * p] = transforms[o] * x + transforms[o + 4] * y + transforms[o + 8] * z;
    rest[3 * p + 1] = transforms[o + 1] * x + transforms[o + 5] * y + transforms[o + 9] * z;
    rest[3 * p + 2] = transforms[o + 2] * x + transforms[o + 6] * y + transforms[o + 10] * z;
  }
  return rest;
}

/** The rest pose: every rotation zero. */
export function restPose(rig: SkinningRig): JointPose {
  return { rotations: new Float64Array(3 * jointCount(rig)) };
}
