/** A mesh as the exporters take it: flat vertex positions (3V, meters, z up) and triangles (3F). */
export interface MeshData {
  name: string;
  vertices: Float32Array;
  faces: Uint32Array | Int32Array;
  /** Linear RGB in [0, 1], used by formats that carry a material (GLB). */
  color?: readonly [number, number, number];
}
