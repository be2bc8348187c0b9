import { describe, expect, it } from 'vitest';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { PLYLoader } from 'three/examples/jsm/loaders/PLYLoader.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import type { BufferGeometry, Mesh } from 'three';
import { writeObj } from '../../src/io/obj';
import { writePly } from '../../src/io/ply';
import { readGlbPositions, writeGlb } from '../../src/io/glb';
import type { MeshData } from '../../src/io/meshData';

function cube(name: string, shift: number): MeshData {
  const vertices = new Float32Array(24);
  for (let i = 0; i < 8; i++) {
    vertices.set([(i & 1) * 0.5 + shift, ((i >> 1) & 1) * 0.25, ((i >> 2) & 1) * 1.7 + 0.123456], 3 * i);
  }
  const faces = new Uint32Array([0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
    2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5]);
  return { name, vertices, faces, color: [0.9, 0.7, 0.6] };
}

/** Corner positions of a mesh, face by face (what a non-indexed loader returns). */
function cornerPositions(mesh: MeshData): Float32Array {
  const out = new Float32Array(mesh.faces.length * 3);
  mesh.faces.forEach((v, i) => out.set(mesh.vertices.subarray(3 * v, 3 * v + 3), 3 * i));
  return out;
}

describe('exporters re-import to the same vertices', () => {
  const skin = cube('skin', 0);
  const wrap = cube('wrap', 2);

  it('OBJ', () => {
    const group = new OBJLoader().parse(writeObj([skin, wrap]));
    expect(group.children).toHaveLength(2);
    [skin, wrap].forEach((mesh, i) => {
      const geometry = (group.children[i] as Mesh).geometry as BufferGeometry;
      const positions = geometry.getAttribute('position').array as Float32Array;
      expect(Array.from(positions)).toEqual(Array.from(cornerPositions(mesh)));
    });
  });

  it('PLY (binary)', () => {
    const geometry = new PLYLoader().parse(writePly(skin));
    expect(Array.from(geometry.getAttribute('position').array)).toEqual(Array.from(skin.vertices));
    expect(Array.from(geometry.getIndex()!.array)).toEqual(Array.from(skin.faces));
  });

  it('GLB (own reader and three.js GLTFLoader)', async () => {
    const glb = writeGlb([skin, wrap]);
    expect(glb.byteLength % 4).toBe(0);
    const positions = readGlbPositions(glb);
    expect(Array.from(positions[0])).toEqual(Array.from(skin.vertices));
    expect(Array.from(positions[1])).toEqual(Array.from(wrap.vertices));
    const gltf = await new GLTFLoader().parseAsync(glb, '');
    const meshes: Mesh[] = [];
    gltf.scene.traverse((object) => {
      if ((object as Mesh).isMesh) meshes.push(object as Mesh);
    });
    expect(meshes.map((m) => m.name).sort()).toEqual(['skin', 'wrap']);
    const loadedSkin = meshes.find((m) => m.name === 'skin')!;
    expect(Array.from(loadedSkin.geometry.getAttribute('position').array)).toEqual(Array.from(skin.vertices));
    expect(Array.from(loadedSkin.geometry.getIndex()!.array)).toEqual(Array.from(skin.faces));
  });
});
