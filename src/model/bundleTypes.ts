/** The asset bundle's JSON contracts (public/models/), as written by `python -m training export`.
 * These types are the only knowledge the browser has of training. */

export type Sex = 'female' | 'male';
export const SEXES: readonly Sex[] = ['female', 'male'];

export interface ManifestEntry {
  path: string;
  sha256: string;
  bytes: number;
}

/** public/models/manifest.json */
export interface Manifest {
  version: number;
  files: Record<string, ManifestEntry>;
}

export interface LatentMeasurement {
  name: string;
  mean_m: number;
  std_m: number;
  units: 'm';
}

export interface LatentInfo {
  index: number;
  name: string;
  group: 'skeleton' | 'soft';
  kind: 'learned' | 'measurement';
  /** Mean and standard deviation over the training codes, in code units. */
  mean: number;
  sigma: number;
  measurement: LatentMeasurement | null;
}

/** public/models/<sex>/model.json */
export interface ModelInfo {
  format: 'tailorme-bundle';
  version: number;
  sex: Sex;
  vertex_count: number;
  files: Record<string, string>;
  /** decoder.onnx; `part_input` picks both layers, the skin or the wrap (decoderParts.ts), and
   * `wrap_reads` says which code entries the wrap part reads. */
  decoder: {
    input: string; input_shape: number[]; output: string; output_shape: number[];
    part_input?: string; parts?: Partial<Record<'both' | 'skin' | 'wrap', number>>;
    wrap_reads?: 'skeleton group' | 'all';
  };
  /** start_step.onnx (skin, decoder vertices, z) → z_next, run `steps` times after the skin
   * encoder; bundles without it start the fit from the encoder's code. */
  start_step?: { steps: number };
  latents: LatentInfo[];
  mean_code: number[];
  /** The training codes' correlation, lower triangle row by row (entry (i, j), j ≤ i, at
   * i(i + 1)/2 + j): random bodies keep the latents' correlations (latentSpace.ts). */
  code_correlation?: { size: number; lower_f32_base64: string };
  /** Per measurement (by latent name), the code change per code unit of its input that its
   * slider moves along (training/model/edit_directions.py); `about` and `config` describe them. */
  measurement_edit_directions?: Record<string, unknown>;
  density_kg_per_m3: number;
  training?: Record<string, unknown>;
}

/** public/models/<sex>/topology.json */
export interface TopologyJson {
  vertex_count: number;
  face_count: number;
  faces_i32_base64: string;
  e_mask_u8_base64?: string;
  /** Wrap vertices the decoder models as skeleton (outside region E, where the wrap follows the skin). */
  decoded_wrap_vertices_i32_base64?: string;
  mirror_pairs_i32_base64?: string;
}

/** public/models/<sex>/skeleton.json: the template's high-resolution bones. */
export interface SkeletonJson {
  vertex_count: number;
  face_count: number;
  vertices_f32_base64: string;
  /** Triangles as int32, or as uint16 when the vertex count allows (the bundle saves bytes). */
  faces_i32_base64?: string;
  faces_u16_base64?: string;
}

/** public/models/<sex>/head_stitch.json (declared where it is read). */
export type { HeadStitchJson } from '../postprocess/headStitch';

/** One joint of public/models/<sex>/rig.json: the anny bone whose head it is, and its parent
 * among the kept joints (−1 for the root; parents come before children). */
export interface RigJointJson {
  name: string;
  bone: string;
  parent: number;
}

/** public/models/<sex>/rig.json: anny's bones reduced to the joints a standing scan bends at
 * (training/export/rig.py), read by src/model/rig.ts. */
export interface RigJson {
  format: 'tailorme-rig';
  units: 'meters';
  joint_count: number;
  joints: RigJointJson[];
  /** Every anny bone's kept joint (the nearest kept ancestor). */
  bone_joint?: Record<string, number>;
  vertex_count: number;
  /** Joints per vertex (largest weight first), shared by skin and wrap. */
  influences: number;
  vertex_joints_u8_base64: string;
  vertex_weights_f32_base64: string;
  /** Joint j = Σ weights[k] · skin[vertices[k]] over k in offsets[j] … offsets[j + 1] − 1. */
  regressor: { entry_count: number; offsets_i32_base64: string; vertices_i32_base64: string; weights_f32_base64: string };
  /** The joint each of skeleton.json's vertices follows rigidly. */
  bone_vertex_count: number;
  bone_joints_u8_base64: string;
  checks?: Record<string, unknown>;
  /** A pose and what Python's skinning makes of a few vertices (the browser's check). */
  test_pose?: RigTestPoseJson;
}

export interface RigTestPoseJson {
  /** Per joint [x, y, z] axis-angle, radians; translation in meters. */
  rotations: number[][];
  translation: number[];
  /** The template skin at the vertices the regressor reads and the test vertices. */
  skin_vertex_count: number;
  skin_vertices_i32_base64: string;
  skin_f32_base64: string;
  joints_f64_base64: string;
  vertex_ids: number[];
  bone_vertex_ids: number[];
  posed_skin_f64_base64: string;
  posed_wrap_f64_base64: string;
  posed_bones_f64_base64: string;
}
