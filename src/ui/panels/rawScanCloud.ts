/** A small viewport in the scan panel for a registered raw scan: its own points (in the model's
 * frame, as placed) coloured by their distance to the registered model. The scan has its own
 * topology, so it is drawn as points: a mesh's triangles add nothing to the distances shown.
 * Renders only when something changed. */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { fitToContainer } from '../../view/layerMesh';

export class RawScanCloud {
  private readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(30, 0.75, 0.05, 50);
  private readonly controls: OrbitControls;
  private readonly cloud = new THREE.Points(new THREE.BufferGeometry(),
    new THREE.PointsMaterial({ size: 3, sizeAttenuation: false, vertexColors: true }));
  private pending = false;

  constructor(private readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: false });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio));
    this.renderer.setClearColor(0xf3f4f6);
    container.append(this.renderer.domElement);
    this.scene.add(this.cloud);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());
    new ResizeObserver(() => this.resize()).observe(container);
  }

  /** The scan's points (metres, 3 per point) and their colours (linear RGB, 3 per point). */
  show(points: Float32Array, colors: Float32Array): void {
    this.cloud.geometry.dispose();
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(points, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
    geometry.computeBoundingBox();
    this.cloud.geometry = geometry;
    const box = geometry.boundingBox;
    if (box && points.length > 0) {
      const center = box.getCenter(new THREE.Vector3());
      const height = Math.max(0.1, box.max.z - box.min.z);
      this.controls.target.copy(center);
      this.camera.position.set(center.x, center.y - 2.6 * height, center.z + 0.1 * height);
      this.controls.update();
    }
    this.resize();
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
