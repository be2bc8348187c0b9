/** Export of the layers shown (OBJ, PLY, GLB) and of the state as JSON, all as local downloads. */
import { writeGlb } from '../io/glb';
import type { MeshData } from '../io/meshData';
import { writeObj } from '../io/obj';
import { writePly } from '../io/ply';
import { downloadFile } from '../io/download';

export type ExportLayer = 'skin' | 'wrap' | 'bones' | 'all';
export type ExportFormat = 'obj' | 'ply' | 'glb';

const COLORS: Record<'skin' | 'wrap' | 'bones', [number, number, number]> = {
  skin: [0.84, 0.6, 0.49], wrap: [0.62, 0.22, 0.2], bones: [0.86, 0.82, 0.7],
};

export interface ShownLayers {
  skin: Float32Array;
  wrap: Float32Array;
  bones: Float32Array;
  faces: Uint32Array;
  boneFaces: Uint32Array;
}

function meshes(layers: ShownLayers, layer: ExportLayer): MeshData[] {
  const all: MeshData[] = [
    { name: 'skin', vertices: layers.skin, faces: layers.faces, color: COLORS.skin },
    { name: 'wrap', vertices: layers.wrap, faces: layers.faces, color: COLORS.wrap },
    { name: 'bones', vertices: layers.bones, faces: layers.boneFaces, color: COLORS.bones },
  ];
  return layer === 'all' ? all : all.filter((m) => m.name === layer);
}

/** Writes the file and returns its name. PLY holds one mesh: "all" gives one file per layer. */
export function exportLayers(layers: ShownLayers, layer: ExportLayer, format: ExportFormat, prefix: string): string[] {
  const selected = meshes(layers, layer);
  if (format === 'obj') {
    const name = `${prefix}-${layer}.obj`;
    downloadFile(name, writeObj(selected), 'model/obj');
    return [name];
  }
  if (format === 'glb') {
    const name = `${prefix}-${layer}.glb`;
    downloadFile(name, writeGlb(selected), 'model/gltf-binary');
    return [name];
  }
  return selected.map((mesh) => {
    const name = `${prefix}-${mesh.name}.ply`;
    downloadFile(name, writePly(mesh), 'application/octet-stream');
    return name;
  });
}
