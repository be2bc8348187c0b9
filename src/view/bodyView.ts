/** The 3D view: translucent skin over opaque bones (and the wrap on request), a tape line for
 * the active circumference, orbit controls and preset views. Renders on demand only: a frame
 * is drawn when something visible changed (geometry, settings, size or the camera). On a
 * software renderer the same scene is drawn more cheaply (renderTier.ts). Knows nothing of ORT
 * or UI. */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { BoneLevels } from './boneLevels';
import { boneMaterial, skinDepthMaterial, skinMaterial, tapeMaterial, wrapMaterial } from './materials';
import { dynamicGeometry, fitToContainer, updateGeometry } from './layerMesh';
import { lifeSizePlan, type LifeSizePlan } from './lifeSize';
import { chooseDetail } from './meshDetail';
import { renderSettings, renderTierOf, type RenderSettings, type RenderTier } from './renderTier';
import { webglRendererName } from './webglProbe';

export type ViewDirection = 'front' | 'side' | 'back';

export interface LayerTopologyForView {
  vertexCount: number;
  faces: Uint32Array;
  boneVertexCount: number;
  boneFaces: Uint32Array;
}

export interface BodyViewOptions {
  /** How to draw; by default the renderer's name decides (renderTier.ts). */
  tier?: RenderTier;
}

export class BodyView {
  readonly renderer: THREE.WebGLRenderer;
  readonly renderTier: RenderTier;
  private readonly settings: RenderSettings;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(28, 1, 0.05, 50);
  private readonly controls: OrbitControls;
  private readonly skin: THREE.Mesh<THREE.BufferGeometry, THREE.MeshStandardMaterial>;
  private readonly skinDepth: THREE.Mesh;
  private readonly wrap = new THREE.Mesh(new THREE.BufferGeometry(), wrapMaterial());
  private readonly bones = new THREE.Mesh(new THREE.BufferGeometry(), boneMaterial());
  private boneLevels: BoneLevels;
  private boneLevel = 0;
  private readonly tape = new THREE.LineLoop(new THREE.BufferGeometry(), tapeMaterial());
  private framePending = false;
  private bonesWanted = true;
  private wrapWanted = false;
  private readonly frameCallbacks: (() => void)[] = [];
  private paused = false;
  private framed = false;
  private center = new THREE.Vector3(0, 0, 0.9);
  private distance = 4.2;
  framesRendered = 0;

  constructor(private readonly container: HTMLElement, options: BodyViewOptions = {}) {
    this.renderTier = options.tier ?? renderTierOf(webglRendererName());
    this.settings = renderSettings(this.renderTier);
    this.boneLevels = new BoneLevels(this.settings.boneCellSizes);
    this.renderer = new THREE.WebGLRenderer({ antialias: this.settings.antialias, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, this.settings.maxPixelRatio));
    this.renderer.domElement.dataset.renderTier = this.renderTier;
    this.skin = new THREE.Mesh(new THREE.BufferGeometry(), skinMaterial(this.settings.skinSheen));
    this.skinDepth = new THREE.Mesh(this.skin.geometry, skinDepthMaterial());
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.renderer.toneMapping = THREE.NeutralToneMapping;
    this.renderer.sortObjects = true;
    container.appendChild(this.renderer.domElement);
    this.renderer.domElement.setAttribute('aria-label', '3D view of the body: drag to orbit, wheel or pinch to zoom');
    this.renderer.domElement.tabIndex = 0;

    this.scene.background = new THREE.Color(0.93, 0.94, 0.95);
    this.camera.up.set(0, 0, 1);
    this.addLights();

    // Draw order: bones, wrap, skin depth pre-pass, translucent skin, tape on top.
    this.bones.renderOrder = 0;
    this.wrap.renderOrder = 1;
    this.skinDepth.renderOrder = 2;
    this.skin.renderOrder = 3;
    this.tape.renderOrder = 4;
    // Everything stays hidden until the first body is decoded.
    for (const mesh of [this.bones, this.wrap, this.skinDepth, this.skin, this.tape]) {
      mesh.frustumCulled = false;
      mesh.visible = false;
      this.scene.add(mesh);
    }

    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.controls.minDistance = 0.5;
    this.controls.maxDistance = 10;
    this.controls.listenToKeyEvents(this.renderer.domElement); // arrow keys pan the focused view
    this.controls.addEventListener('change', () => this.requestRender());
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  private addLights(): void {
    this.scene.add(new THREE.HemisphereLight(0xfff6ec, 0x5a5560, 0.9));
    const key = new THREE.DirectionalLight(new THREE.Color(1, 0.96, 0.9), 1.8);
    key.position.set(-2, -3, 4);
    const fill = new THREE.DirectionalLight(new THREE.Color(0.85, 0.9, 1), 0.6);
    fill.position.set(3, -1, 1);
    const rim = new THREE.DirectionalLight(new THREE.Color(1, 1, 1), 0.9);
    rim.position.set(0, 4, 2);
    this.scene.add(key, fill, rim);
  }

  /** New topology (model loaded or sex switched): attributes are sized once here. */
  setTopology(topology: LayerTopologyForView, templateBones: Float32Array): void {
    for (const mesh of [this.skin, this.wrap]) mesh.geometry.dispose();
    const skinGeometry = dynamicGeometry(topology.vertexCount, topology.faces);
    this.skin.geometry = skinGeometry;
    this.skinDepth.geometry = skinGeometry;
    this.wrap.geometry = dynamicGeometry(topology.vertexCount, topology.faces);
    this.boneLevels.setTopology(topology.boneVertexCount, topology.boneFaces, templateBones);
    this.bones.geometry = this.boneLevels.geometry(this.boneLevel);
    this.framed = false;
  }

  /** New layers (wrapNormals null: the wrap's normals come later, by setWrapNormals). */
  setSkinAndWrap(skin: Float32Array, skinNormals: Float32Array, wrap: Float32Array, wrapNormals: Float32Array | null): void {
    updateGeometry(this.skin.geometry, skin, skinNormals);
    updateGeometry(this.wrap.geometry, wrap, wrapNormals);
    this.skin.visible = true;
    this.skinDepth.visible = this.skin.material.transparent;
    this.bones.visible = this.bonesWanted;
    this.wrap.visible = this.wrapWanted;
    if (!this.framed) this.frame(skin);
    this.requestRender();
  }

  setWrapNormals(normals: Float32Array): void {
    updateGeometry(this.wrap.geometry, null, normals);
    if (this.wrap.visible) this.requestRender();
  }

  setBones(vertices: Float32Array, normals: Float32Array): void {
    this.boneLevels.setVertices(vertices, normals);
    // Hidden bones are brought up to date when they are next drawn.
    if (this.bones.visible) this.requestRender();
  }

  setLayerVisibility(layers: { bones: boolean; wrap: boolean }): void {
    this.bonesWanted = layers.bones;
    this.wrapWanted = layers.wrap;
    this.bones.visible = layers.bones && this.skin.visible;
    this.wrap.visible = layers.wrap && this.skin.visible;
    this.requestRender();
  }

  /** Skin opacity in (0, 1]; at 1 the skin is drawn opaque with depth writes (no blending). */
  setSkinOpacity(opacity: number): void {
    const material = this.skin.material;
    const opaque = opacity >= 0.999;
    material.opacity = opacity;
    if (material.transparent === opaque) {
      material.transparent = !opaque;
      material.depthWrite = opaque;
      material.needsUpdate = true;
    }
    this.skinDepth.visible = !opaque && this.skin.visible;
    this.requestRender();
  }

  /** Shows a tape polygon (flat xy) at height z, or hides it (null). */
  setTape(tape: { height: number; hull: Float32Array } | null): void {
    if (!tape || tape.hull.length < 4) {
      // No tape shown, and none before: nothing on screen changes.
      if (!this.tape.visible) return;
      this.tape.visible = false;
    } else {
      const points = new Float32Array((tape.hull.length / 2) * 3);
      for (let i = 0, j = 0; i < tape.hull.length; i += 2, j += 3) {
        points[j] = tape.hull[i];
        points[j + 1] = tape.hull[i + 1];
        points[j + 2] = tape.height;
      }
      this.tape.geometry.dispose();
      this.tape.geometry = new THREE.BufferGeometry();
      this.tape.geometry.setAttribute('position', new THREE.BufferAttribute(points, 3));
      this.tape.visible = true;
    }
    this.requestRender();
  }

  /** Preset views: the body faces -y, its left is +x. */
  view(direction: ViewDirection): void {
    const offsets: Record<ViewDirection, THREE.Vector3> = {
      front: new THREE.Vector3(0, -1, 0.08),
      side: new THREE.Vector3(1, 0, 0.08),
      back: new THREE.Vector3(0, 1, 0.08),
    };
    this.camera.position.copy(this.center).addScaledVector(offsets[direction].normalize(), this.distance);
    this.controls.target.copy(this.center);
    this.controls.update();
    this.requestRender();
  }

  /** Turns the camera about the body's vertical axis by `radians` (a turntable step), keeping
   * its distance and height. */
  turn(radians: number): void {
    const offset = this.camera.position.clone().sub(this.controls.target);
    offset.applyAxisAngle(new THREE.Vector3(0, 0, 1), radians);
    this.camera.position.copy(this.controls.target).add(offset);
    this.controls.update();
    this.requestRender();
  }

  private frame(skin: Float32Array): void {
    let low = Infinity;
    let high = -Infinity;
    let cx = 0;
    let cy = 0;
    for (let i = 0; i < skin.length; i += 3) {
      cx += skin[i];
      cy += skin[i + 1];
      low = Math.min(low, skin[i + 2]);
      high = Math.max(high, skin[i + 2]);
    }
    const n = skin.length / 3;
    this.center.set(cx / n, cy / n, (low + high) / 2);
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    this.distance = ((high - low) * 0.64) / Math.tan(fov / 2);
    this.center.z += (high - low) * 0.06; // the body sits a little low: the toolbar is on top
    this.framed = true;
    this.view('front');
  }

  /** Faces the body from the distance at which it shows at true size on a screen of `pxPerCm`
   * CSS px per cm, or at the largest scale that fits; the plan says which. */
  showLifeSize(pxPerCm: number, statureM: number): LifeSizePlan {
    const plan = lifeSizePlan({ pxPerCm, viewportHeightPx: this.container.clientHeight, fovDeg: this.camera.fov, bodyHeightM: statureM });
    this.distance = plan.distanceM;
    this.controls.maxDistance = Math.max(this.controls.maxDistance, plan.distanceM);
    this.view('front');
    return plan;
  }

  /** Stops drawing (benchmarks time decodes apart from software rendering); resumes with a frame. */
  setPaused(paused: boolean): void {
    this.paused = paused;
    if (!paused) this.requestRender();
  }

  requestRender(): void {
    if (this.framePending || this.paused) return;
    this.framePending = true;
    requestAnimationFrame(() => {
      this.framePending = false;
      if (this.bones.visible) this.selectBoneLevel();
      this.renderer.render(this.scene, this.camera);
      this.framesRendered++;
      for (const callback of this.frameCallbacks.splice(0)) callback();
    });
  }

  /** The bones at the coarsest level whose cells are small enough on screen now. */
  private selectBoneLevel(): void {
    const { boneCellSizes, boneMaxCellPixels } = this.settings;
    if (boneCellSizes.length > 1) {
      const distance = this.camera.position.distanceTo(this.controls.target);
      this.boneLevel = chooseDetail(boneCellSizes, distance, this.camera.fov, this.renderer.domElement.height, boneMaxCellPixels);
    }
    this.bones.geometry = this.boneLevels.geometry(this.boneLevel);
  }

  /** Bone triangles in the last frame drawn (fewer on a software renderer at a distance). */
  get boneTrianglesDrawn(): number {
    return this.boneLevels.triangleCount(this.boneLevel);
  }

  /** Calls back once the next requested frame has been drawn. */
  afterNextRender(callback: () => void): void {
    this.frameCallbacks.push(callback);
    this.requestRender();
  }

  private resize(): void {
    fitToContainer(this.renderer, this.camera, this.container);
    this.requestRender();
  }
}
