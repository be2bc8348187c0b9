/** A mesh whose positions and normals change every decode and whose triangles never do:
 * attributes are allocated once with DynamicDrawUsage and updated in place. */
import * as THREE from 'three';

export function dynamicGeometry(vertexCount: number, faces: Uint32Array): THREE.BufferGeometry {
  const geometry = new THREE.BufferGeometry();
  const position = new THREE.BufferAttribute(new Float32Array(3 * vertexCount), 3);
  const normal = new THREE.BufferAttribute(new Float32Array(3 * vertexCount), 3);
  position.setUsage(THREE.DynamicDrawUsage);
  normal.setUsage(THREE.DynamicDrawUsage);
  geometry.setAttribute('position', position);
  geometry.setAttribute('normal', normal);
  geometry.setIndex(new THREE.BufferAttribute(faces, 1));
  return geometry;
}

/** Copies one decode into the attributes (normals null: they stay, and come later). The bounding sphere is computed for the first body only:
 * these meshes are never frustum-culled and their draw order is fixed by renderOrder, so a sphere
 * per decode (two passes over 13k vertices on the critical path) would buy nothing. */
export function updateGeometry(geometry: THREE.BufferGeometry, positions: Float32Array | null, normals: Float32Array | null): void {
  const position = geometry.getAttribute('position') as THREE.BufferAttribute;
  const normal = geometry.getAttribute('normal') as THREE.BufferAttribute;
  if (positions) {
    (position.array as Float32Array).set(positions);
    position.needsUpdate = true;
  }
  if (normals) {
    (normal.array as Float32Array).set(normals);
    normal.needsUpdate = true;
  }
  if (geometry.boundingSphere === null) geometry.computeBoundingSphere();
}

/** Fits a renderer and its perspective camera to the container's current size. */
export function fitToContainer(renderer: THREE.WebGLRenderer, camera: THREE.PerspectiveCamera,
  container: HTMLElement): void {
  const width = Math.max(1, container.clientWidth);
  const height = Math.max(1, container.clientHeight);
  renderer.setSize(width, height, false);
  camera.aspect = width / height;
  camera.updateProjectionMatrix();
}
