/** Wavefront OBJ text: one `o` block per mesh, meters, z up (as the model), 1-based indices. */
import type { MeshData } from './meshData';

export function writeObj(meshes: readonly MeshData[]): string {
  const lines: string[] = ['# TailorMe Web export (meters, z up, +x body left, -y body front)'];
  let offset = 1;
  for (const mesh of meshes) {
    lines.push(`o ${mesh.name}`);
    const v = mesh.vertices;
    for (let i = 0; i < v.length; i += 3) lines.push(`v ${v[i]} ${v[i + 1]} ${v[i + 2]}`);
    const f = mesh.faces;
    for (let i = 0; i < f.length; i += 3) {
      lines.push(`f ${f[i] + offset} ${f[i + 1] + offset} ${f[i + 2] + offset}`);
    }
    offset += v.length / 3;
  }
  lines.push('');
  return lines.join('\n');
}
