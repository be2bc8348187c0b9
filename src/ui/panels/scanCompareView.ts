/** A small second viewport in the scan panel for the two comparisons of Section 6.5 / Fig. 11
 * that the main view has no layer for: the original scan overlaid (as a wireframe) on the
 * edited person, and the person coloured by its displacement from the scan. It reuses the
 * view module's dynamic geometry helpers and renders only when something changed. */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { dynamicGeometry, fitToContainer, updateGeometry } from '../../view/layerMesh';

export type CompareMode = 'overlay' | 'heatmap';

export class ScanCompareView {
  private readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(30, 0.75, 0.05, 50);
  private readonly controls: OrbitControls;
  private readonly person = new THREE.Mesh(new THREE.BufferGeometry(),
    new THREE.MeshStandardMaterial({ color: 0xd8b8a0, roughness: 0.7 }));
  private readonly scan = new THREE.Mesh(new THREE.BufferGeometry(),
    new THREE.MeshBasicMaterial({ color: 0x1d6fd6, wireframe: true, transparent: true, opacity: 0.35 }));
  private vertexCount = 0;
  private pending = false;
  private framed = false;

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio));
    this.renderer.setClearColor(0xf3f4f6);
    container.append(this.renderer.domElement);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6), this.person, this.scan);
    const light = new THREE.DirectionalLight(0xffffff, 1.4);
    light.position.set(1, -2, 2);
    this.scene.add(light);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());
    new ResizeObserver(() => this.resize()).observe(container);
  }

  setTopology(faces: Uint32Array, vertexCount: number): void {
    if (vertexCount === this.vertexCount) return;
    this.vertexCount = vertexCount;
    for (const mesh of [this.person, this.scan]) {
      mesh.geometry.dispose();
      mesh.geometry = dynamicGeometry(vertexCount, faces);
    }
    const colors = new THREE.BufferAttribute(new Float32Array(3 * vertexCount).fill(1), 3);
    colors.setUsage(THREE.DynamicDrawUsage);
    this.person.geometry.setAttribute('color', colors);
  }

  /** The person (with its normals) and the scan; `colors` (linear RGB, 3N) for the heatmap. */
  show(mode: CompareMode, person: Float32Array, personNormals: Float32Array, scan: Float32Array,
    colors: Float32Array | null): void {
    updateGeometry(this.person.geometry, person, personNormals);
    updateGeometry(this.scan.geometry, scan, personNormals);
    const material = this.person.material as THREE.MeshStandardMaterial;
    const heat = mode === 'heatmap' && colors !== null;
    if (heat) {
      const attribute = this.person.geometry.getAttribute('color') as THREE.BufferAttribute;
      (attribute.array as Float32Array).set(colors);
      attribute.needsUpdate = true;
    }
    if (material.vertexColors !== heat) {
      material.vertexColors = heat;
      material.color.set(heat ? 0xffffff : 0xd8b8a0);
      material.needsUpdate = true;
    }
    this.scan.visible = mode === 'overlay';
    if (!this.framed) this.frame(person);
    this.requestRender();
  }

  private frame(points: Float32Array): void {
    this.person.geometry.computeBoundingBox();
    const box = this.person.geometry.boundingBox;
    if (!box || points.length === 0) return;
    const center = box.getCenter(new THREE.Vector3());
    const height = box.max.z - box.min.z;
    this.controls.target.copy(center);
    this.camera.position.set(center.x, center.y - 2.2 * height, center.z + 0.1 * height);
    this.controls.update();
    this.framed = true;
  }

  private resize(): void {
    fitToContainer(this.renderer, this.camera, this.container);
    this.requestRender();
  }

  private requestRender(): void {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.renderer.render(this.scene, this.camera);
    });
  }
}
