/** The bones' geometries at each level of detail (level 0 the full mesh, the others coarser
 * copies from meshDetail.ts). Only the level drawn is kept current: the others are made, or
 * brought up to the latest bones, when they are first drawn again. */
import type * as THREE from 'three';
import { vertexNormals } from '../geometry/normals';
import { connectedParts, gatherVertices, reduceMesh, type ReducedMesh } from './meshDetail';
import { dynamicGeometry, updateGeometry } from './layerMesh';

interface Level {
  mesh: ReducedMesh | null;
  geometry: THREE.BufferGeometry;
  current: boolean;
}

export class BoneLevels {
  private vertexCount = 0;
  private faces: Uint32Array = new Uint32Array(0);
  private parts: Int32Array | null = null;
  private vertices: Float32Array = new Float32Array(0);
  private normals: Float32Array = new Float32Array(0);
  private levels: (Level | null)[] = [];

  /** `cellSizes`: finest first, 0 (the full mesh) at index 0. */
  constructor(readonly cellSizes: readonly number[]) {
    if (cellSizes[0] !== 0) throw new Error('BoneLevels: level 0 must be the full mesh (cell size 0)');
  }

  /** A new skeleton: its template pose (the coarse copies are clustered in it). */
  setTopology(vertexCount: number, faces: Uint32Array, template: Float32Array): void {
    this.dispose();
    this.vertexCount = vertexCount;
    this.faces = faces;
    this.parts = null;
    this.levels = this.cellSizes.map(() => null);
    this.vertices = Float32Array.from(template);
    this.normals = vertexNormals(template, faces);
  }

  /** The latest bones (full mesh, with their normals), copied: a level drawn later must not
   * depend on the caller keeping these arrays as they are. */
  setVertices(vertices: Float32Array, normals: Float32Array): void {
    if (vertices.length !== this.vertices.length || normals.length !== this.vertices.length) {
      throw new Error(`BoneLevels: ${vertices.length / 3} bone vertices and ${normals.length / 3} normals for a skeleton of ${this.vertices.length / 3}`);
    }
    this.vertices.set(vertices);
    this.normals.set(normals);
    for (const level of this.levels) if (level) level.current = false;
  }

  /** The geometry of `level`, current with the latest bones. */
  geometry(level: number): THREE.BufferGeometry {
    const entry = this.levels[level] ?? this.makeLevel(level);
    if (!entry.current) {
      if (entry.mesh) {
        const { vertices } = entry.mesh;
        const position = entry.geometry.getAttribute('position').array as Float32Array;
        const normal = entry.geometry.getAttribute('normal').array as Float32Array;
        updateGeometry(entry.geometry, gatherVertices(this.vertices, vertices, position), gatherVertices(this.normals, vertices, normal));
      } else {
        updateGeometry(entry.geometry, this.vertices, this.normals);
      }
      entry.current = true;
    }
    return entry.geometry;
  }

  /** Triangles drawn at `level` (made if it was not yet). */
  triangleCount(level: number): number {
    const entry = this.levels[level] ?? this.makeLevel(level);
    return (entry.geometry.index?.count ?? 0) / 3;
  }

  dispose(): void {
    for (const level of this.levels) level?.geometry.dispose();
    this.levels = [];
  }

  private makeLevel(level: number): Level {
    if (level < 0 || level >= this.cellSizes.length) throw new Error(`BoneLevels: no level ${level}`);
    let entry: Level;
    if (level === 0) {
      entry = { mesh: null, geometry: dynamicGeometry(this.vertexCount, this.faces), current: false };
    } else {
      this.parts ??= connectedParts(this.vertexCount, this.faces);
      // Clustered in the pose shown when the level is first drawn: any pose gives a valid copy,
      // and a warp moves the kept vertices with their bones.
      const mesh = reduceMesh(this.vertices, this.faces, this.cellSizes[level], this.parts);
      entry = { mesh, geometry: dynamicGeometry(mesh.vertices.length, mesh.faces), current: false };
    }
    this.levels[level] = entry;
    return entry;
  }
}
