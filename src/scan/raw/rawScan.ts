/** A raw body scan as a scanner, phone app or photogrammetry tool writes it: its own topology
 * (or none, for a point cloud), its own units and axes. Every reader in this folder returns
 * one, so placement and the later registration see a single shape of data. */

export type RawScanFormat =
  | 'obj'
  | 'ply-ascii'
  | 'ply-binary-little-endian'
  | 'ply-binary-big-endian'
  | 'stl-binary'
  | 'stl-ascii'
  | 'gltf'
  | 'glb';

export interface RawScan {
  /** xyz of each vertex, in the file's units and axes. */
  positions: Float32Array;
  /** Triangles, three vertex indices each (0-based); null for a point cloud. */
  faces: Uint32Array | null;
  sourceFormat: RawScanFormat;
  /** What the reader did that the user may want to know (polygons split, parts skipped). */
  notes: string[];
}

/** Called with the fraction of the file read so far, from 0 to 1, so a worker can report. */
export type ReadProgress = (fraction: number) => void;

/** Raw scans run from 50k to 2M vertices; more is beyond what the browser fits in memory
 * beside the model. */
export const MAX_RAW_SCAN_VERTICES = 2_000_000;
/** 256 MB: 2M vertices with their 4M triangles are about 200 MB as binary STL, the format
 * that stores the most bytes per vertex. */
export const MAX_RAW_SCAN_BYTES = 256 * 1024 * 1024;

export const formatCount = (n: number): string => n.toLocaleString('en-US');
