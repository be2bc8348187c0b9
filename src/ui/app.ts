/** Wires the parts together: the store owns the body state; the model client decodes it in the
 * worker; the view shows it; controls, readouts, URL and files observe and edit the store. */
import { AssetError, fetchManifest, VerifiedAssets } from '../model/assets';
import { BodyModelClient } from '../model/bodyModelClient';
import { SEXES, type LatentInfo, type ModelInfo, type Sex } from '../model/bundleTypes';
import { sampleCode, seededUniform, type LatentGroup } from '../model/latentSpace';
import type { DecodedBody, DecodedLayers, LoadedModel, SettledBody } from '../model/protocol';
import { BodyView, type ViewDirection } from '../view/bodyView';
import { BodyStore } from './bodyStore';
import { DEFAULT_DENSITY_KG_PER_M3, type BodyState } from './bodyState';
import { exportLayers, type ExportFormat, type ExportLayer } from './exportActions';
import { LatentControls } from './latentControls';
import { computeReadouts, renderReadouts, type BodyReadouts } from './readouts';
import { candidateFromStateFile, parseStateFile, toStateFile } from './stateFile';
import { checkBodyState, checkDensity, DENSITY_RANGE_KG_PER_M3 } from './stateValidation';
import { setupTabs } from './tabs';
import { installTestHook } from './testHook';
import { ScanPanel } from './scan-panel';
import { encodeStateHash, readStateHash, sexInHash } from './urlState';
import { downloadFile } from '../io/download';

const byId = <T extends HTMLElement>(id: string): T => {
  const element = document.getElementById(id);
  if (!element) throw new Error(`page element #${id} is missing`);
  return element as T;
};

export class App {
  private readonly view = new BodyView(byId('viewport'));
  private readonly store: BodyStore;
  private readonly client: BodyModelClient;
  private readonly controls: LatentControls;
  private readonly scanPanel: ScanPanel;
  private infos: Partial<Record<Sex, ModelInfo>> = {};
  private loadedModel: LoadedModel | null = null;
  private loadingSex: Sex | null = null;
  private shown: DecodedBody | null = null;
  private shownBones: Float32Array | null = null;
  /** Of the model worker's last bones, those tied to region E (they follow its skin). */
  private boneRegionE: Uint8Array | null = null;
  /** The body shown after the model worker's collision step (null: the decoded body). */
  private settledShown: SettledBody | null = null;
  private readoutsShown: BodyReadouts | null = null;
  private activeTape: string | null = null;
  private hashTimer = 0;
  private idleWaiters: (() => void)[] = [];
  private boneWaiters: (() => void)[] = [];
  /** Called when a decode's layers are drawn, and when its readouts are shown. */
  private decodeListeners: (() => void)[] = [];
  private readoutListeners: (() => void)[] = [];
  /** The timings of the last layers drawn. */
  private drawnTimings: { inferenceMs: number; workerMs: number; wrapInWorker: boolean } | null = null;
  private drawnSkin: Float32Array | null = null;
  private shownIsCurrent = false;
  private bonesAreCurrent = false;
  private firstBodyMs: number | null = null;
  private decodes = 0;
  /** The error shown, if any: test-hook waits fail with it instead of hanging. */
  private failure: string | null = null;
  private failureListeners: ((error: Error) => void)[] = [];
  private failureIsAsset = false;

  constructor(private readonly modelsUrl: string) {
    const sex = sexInHash(location.hash) ?? 'female';
    this.store = new BodyStore({ sex, code: [], densityKgPerM3: DEFAULT_DENSITY_KG_PER_M3 });
    this.client = new BodyModelClient({
      ready: (model) => this.onReady(model),
      layers: (layers) => {
        if (!this.scanPanel.active) this.showLayers(layers);
      },
      wrapShown: () => byId<HTMLInputElement>('show-wrap').checked,
      decoded: (body, latest) => {
        if (!this.scanPanel.interceptDecoded(body, latest)) this.onDecoded(body, latest);
      },
      wantsBones: () => !this.scanPanel.active,
      resolvesCollisions: () => byId<HTMLInputElement>('resolve-collisions').checked,
      bones: (bones) => {
        if (this.scanPanel.active) return;
        if (bones.settled) this.showSettled(bones.settled);
        this.showCollisionStatus(bones.settled, true, bones.collisionFailure);
        this.shownBones = bones.vertices;
        this.boneRegionE = bones.inRegionE;
        this.view.setBones(bones.vertices, bones.normals);
        this.bonesAreCurrent = true;
        this.flush(this.boneWaiters);
        this.flushIdle();
      },
      error: (message, file) => this.showError(message, file),
    }, modelsUrl);
    this.controls = new LatentControls({ skeleton: byId('panel-skeleton'), soft: byId('panel-soft') }, this.store, {
      activeMeasurement: (name) => {
        this.activeTape = name;
        this.showTape();
      },
    });
    this.scanPanel = new ScanPanel({ modelsUrl, scanSession: () => this.client.scanSession(), sex: () => this.store.state.sex, code: () => this.store.state.code,
      latents: () => this.latents(), sampler: () => this.loadedModel?.sampler ?? null,
      setCode: (code) => this.setCheckedCode(code, 'The fitted body'), release: () => this.client.decode(this.store.state.code),
      show: (person, latest) => {
        this.onDecoded(person, latest);
        this.shownBones = person.bones;
        this.boneRegionE = null;
        this.showCollisionStatus(null, false); // the scan flow post-processes by its own steps
        this.view.setBones(person.bones, person.boneNormals);
        this.bonesAreCurrent = true;
        this.flush(this.boneWaiters);
        this.flushIdle();
      } });
    this.scanPanel.mount(document.querySelector<HTMLElement>('aside.panel')!);
    this.store.subscribe((state, previous) => this.onStateChange(state, previous));
    this.wirePage();
    this.installHook();
    void this.loadInfos();
    this.loadModel(sex);
  }

  /** model.json of both sexes (verified): the store needs their codes before a switch. */
  private async loadInfos(): Promise<void> {
    try {
      const verified = new VerifiedAssets(this.modelsUrl, await fetchManifest(this.modelsUrl));
      await Promise.all(SEXES.map(async (sex) => {
        this.infos[sex] = await verified.json<ModelInfo>(`${sex}/model.json`);
      }));
    } catch (error) {
      if (error instanceof AssetError) this.showError(error.message, error.file);
      else this.showError(String(error));
    }
  }

  private loadModel(sex: Sex): void {
    this.loadingSex = sex;
    this.shownIsCurrent = false;
    byId('loading').hidden = false;
    byId('loading').textContent = `Loading the ${sex} body model…`;
    this.client.load(sex);
  }

  private onReady(model: LoadedModel): void {
    if (model.sex !== this.loadingSex) return;
    this.loadingSex = null;
    // A failure of an earlier step no longer holds once a model loads (a later body is
    // processed afresh); a broken asset's message stays.
    this.clearPassingFailure();
    this.loadedModel = model;
    this.infos[model.sex] = model.info;
    this.view.setTopology({ vertexCount: model.info.vertex_count, faces: model.faces,
      boneVertexCount: model.boneVertexCount, boneFaces: model.boneFaces }, model.templateBones);
    this.shownBones = model.templateBones;
    this.controls.build(model.info.latents, model.editDirections);
    const state = this.store.state;
    if (state.code.length !== model.info.latents.length) {
      this.store.replace(this.initialState(model.info));
    } else {
      this.controls.update(state);
      this.client.decode(state.code);
    }
    byId<HTMLInputElement>(`sex-${model.sex}`).checked = true;
  }

  /** The body of the page's link, checked; the mean body when there is none or it is refused. */
  private initialState(info: ModelInfo): BodyState {
    const defaultDensity = info.density_kg_per_m3 ?? DEFAULT_DENSITY_KG_PER_M3;
    const mean: BodyState = { sex: info.sex, code: info.mean_code.slice(), densityKgPerM3: defaultDensity };
    const reading = readStateHash(location.hash);
    if (reading.kind === 'empty') return mean;
    const instead = `the mean ${info.sex} body is shown instead`;
    if (reading.kind === 'broken') {
      this.showNotice([`The link could not be read (${reading.problem}): ${instead}.`]);
      return mean;
    }
    const checked = checkBodyState(reading.candidate, info.latents, 'The link', defaultDensity);
    if (!checked.state) {
      this.showNotice([...checked.notes.map((note, i) => (i === 0 ? `${note}; ${instead}` : note))]);
      return { ...mean, densityKgPerM3: checkDensity(reading.candidate.densityKgPerM3, defaultDensity, 'The link').densityKgPerM3 };
    }
    this.showNotice(checked.notes);
    return checked.state;
  }

  /** A link followed while the page is open (hash edited, back / forward). */
  private followLink(): void {
    const reading = readStateHash(location.hash);
    if (reading.kind === 'empty') return;
    const unchanged = 'the body shown is unchanged';
    if (reading.kind === 'broken') {
      this.showNotice([`The link could not be read (${reading.problem}): ${unchanged}.`]);
      return;
    }
    this.applyOutsideState(reading.candidate.sex, (latents) => checkBodyState(reading.candidate, latents, 'The link',
      this.store.state.densityKgPerM3), []);
  }

  /** A state from a link or a file: checked against its model's latents, then one undo step. */
  private applyOutsideState(sex: Sex, check: (latents: readonly LatentInfo[]) => ReturnType<typeof checkBodyState>, notes: string[]): void {
    const info = this.infos[sex];
    if (!info) {
      this.showNotice([`The ${sex} model is not loaded yet: the body shown is unchanged.`]);
      return;
    }
    const checked = check(info.latents);
    if (!checked.state) {
      this.showNotice([...checked.notes.map((note, i) => (i === 0 ? `${note}; the body shown is unchanged` : note)), ...notes]);
      return;
    }
    if (checked.state.sex !== this.store.state.sex) this.scanPanel.modelChanging();
    this.store.setState(checked.state);
    this.showNotice([...checked.notes, ...notes]);
  }

  /** A code from inside the app (a fit, a random sample) through the same check as a link. */
  private setCheckedCode(code: readonly number[], what: string): void {
    const checked = checkBodyState({ sex: this.store.state.sex, code, densityKgPerM3: this.store.state.densityKgPerM3 }, this.latents(), what);
    if (!checked.state) {
      this.showNotice(checked.notes);
      return;
    }
    if (checked.notes.length > 0) this.showNotice(checked.notes);
    this.store.setCode(checked.state.code);
  }

  /** Says what was refused or clamped (sentences end with a full stop); nothing: hides it. */
  private showNotice(notes: readonly string[]): void {
    const notice = byId('notice');
    notice.hidden = notes.length === 0;
    byId('notice-text').textContent = notes.map((note) => (/[.!?]$/.test(note) ? note : `${note}.`)).join(' ');
  }

  private onStateChange(state: BodyState, previous: BodyState): void {
    this.shownIsCurrent = false;
    this.bonesAreCurrent = false;
    this.scheduleHash(state);
    byId<HTMLButtonElement>('undo').disabled = !this.store.canUndo;
    byId<HTMLButtonElement>('redo').disabled = !this.store.canRedo;
    byId<HTMLInputElement>('density').value = String(state.densityKgPerM3);
    if (state.sex !== previous.sex || state.sex !== this.loadedModel?.sex) {
      if (this.loadingSex !== state.sex) this.loadModel(state.sex);
      return;
    }
    // The worker starts decoding before the sliders are redrawn (that DOM work then overlaps it).
    if (state.code !== previous.code) this.client.decode(state.code);
    this.controls.update(state);
    if (state.code === previous.code) {
      this.shownIsCurrent = true;
      this.bonesAreCurrent = true;
      this.updateReadouts();
      this.flushIdle();
    }
  }

  /** A decode's first answer: the layers go to the view at once (the readings follow). */
  private showLayers(layers: DecodedLayers): void {
    this.drawnSkin = layers.skin;
    this.view.setSkinAndWrap(layers.skin, layers.skinNormals, layers.wrap, layers.wrapNormals);
    this.drawnTimings = { inferenceMs: layers.inferenceMs, workerMs: layers.totalMs, wrapInWorker: layers.wrapInWorker };
    // The first body is on screen with the frame after its layers (its readouts follow).
    if (this.firstBodyMs === null) this.view.afterNextRender(() => (this.firstBodyMs ??= performance.now()));
    this.hideLoading();
    for (const listener of this.decodeListeners.splice(0)) listener();
  }

  private hideLoading(): void {
    const loading = byId('loading');
    if (!loading.hidden) loading.hidden = true; // set once: setting it again costs a style pass per decode
  }

  /** A whole body: a decode once its readings arrived, or a fitted person of the scan flow. */
  private onDecoded(body: DecodedBody, latest: boolean): void {
    this.shown = body;
    this.settledShown = null;
    this.decodes++;
    // A decode's layers are drawn already (showLayers): only the wrap's late normals are new.
    const drawn = body.skin === this.drawnSkin;
    if (drawn) this.view.setWrapNormals(body.wrapNormals);
    else this.view.setSkinAndWrap(body.skin, body.skinNormals, body.wrap, body.wrapNormals);
    this.updateReadouts();
    this.showTape();
    if (this.firstBodyMs === null) this.view.afterNextRender(() => (this.firstBodyMs ??= performance.now()));
    this.hideLoading();
    if (!drawn) for (const listener of this.decodeListeners.splice(0)) listener();
    for (const listener of this.readoutListeners.splice(0)) listener();
    if (latest && this.loadingSex === null) {
      this.clearPassingFailure();
      this.shownIsCurrent = true;
      this.flushIdle();
    }
  }

  /** The decoded body after the model worker's collision step: the skin now shown, measured. */
  private showSettled(body: SettledBody): void {
    this.shown = body;
    this.settledShown = body;
    this.view.setSkinAndWrap(body.skin, body.skinNormals, body.wrap, body.wrapNormals);
    this.updateReadouts();
    this.showTape();
  }

  /** What the collision step did to the body shown, beside its switch. */
  private showCollisionStatus(settled: SettledBody | null, modelView = true, failure: string | null = null): void {
    const on = modelView && byId<HTMLInputElement>('resolve-collisions').checked;
    byId('collision-status').textContent = !on ? ''
      : failure ? `collision step failed for this body (${failure}); the decoded skin is shown`
        : settled ? `skin moved at ${settled.skinVerticesMoved.toLocaleString('en')} vertices, by up to ${settled.skinMaxMoveMm.toFixed(0)} mm`
          : 'skin clear of the skeleton';
  }

  /** Idle: the body of the current state is shown, with its bones (and so after its
   * collision step), and nothing is waiting to decode. */
  private get isIdle(): boolean {
    return this.shownIsCurrent && this.bonesAreCurrent && this.client.idle;
  }

  private flushIdle(): void {
    if (this.isIdle) this.flush(this.idleWaiters);
  }

  private updateReadouts(): void {
    if (!this.shown) return;
    this.readoutsShown = computeReadouts(this.shown, this.store.state.densityKgPerM3);
    renderReadouts(byId('readouts'), this.readoutsShown);
  }

  private showTape(): void {
    const tape = this.activeTape && this.shown ? this.shown.tapes[this.activeTape] ?? null : null;
    this.view.setTape(tape);
    document.querySelectorAll<HTMLElement>('.slider-row').forEach((row) =>
      row.classList.toggle('active', row.dataset.latent === this.activeTape));
  }

  private scheduleHash(state: BodyState): void {
    if (state.code.length === 0) return;
    window.clearTimeout(this.hashTimer);
    this.hashTimer = window.setTimeout(() => history.replaceState(null, '', encodeStateHash(state)), 250);
  }

  private showError(message: string, file?: string): void {
    const banner = byId('error');
    banner.hidden = false;
    banner.textContent = file ? `Cannot use the model: ${message}` : message;
    this.failure = banner.textContent;
    this.failureIsAsset = file !== undefined;
    for (const reject of this.failureListeners.splice(0)) reject(new Error(this.failure));
    if (!this.loadedModel || this.loadingSex !== null) byId('loading').textContent = 'The body model could not be loaded.';
  }

  /** A later body decoded and shown: an error of an earlier step no longer holds (a missing or
   * corrupt asset does, until a model loads). */
  private clearPassingFailure(): void {
    if (this.failure === null || this.failureIsAsset) return;
    this.failure = null;
    byId('error').hidden = true;
  }

  private flush(waiters: (() => void)[]): void {
    for (const resolve of waiters.splice(0)) resolve();
  }

  private latents() {
    return this.loadedModel?.info.latents ?? [];
  }

  private wirePage(): void {
    setupTabs(document.querySelector<HTMLElement>('[role=tablist]')!);
    document.querySelectorAll<HTMLInputElement>('input[name=sex]').forEach((input) => {
      input.id = `sex-${input.value}`;
      input.addEventListener('change', () => {
        const sex = input.value as Sex;
        const info = this.infos[sex];
        if (sex === this.store.state.sex) return;
        if (!info) {
          this.showError(`the ${sex} model description is not loaded yet`);
          return;
        }
        this.scanPanel.modelChanging();
        this.store.setSex(sex, info.mean_code);
      });
    });
    byId('undo').addEventListener('click', () => this.store.undo());
    byId('redo').addEventListener('click', () => this.store.redo());
    byId('reset').addEventListener('click', () => {
      if (this.loadedModel) this.store.setCode(this.loadedModel.info.mean_code);
    });
    window.addEventListener('keydown', (event) => {
      const target = event.target as HTMLElement;
      if (target instanceof HTMLInputElement && (target.type === 'number' || target.type === 'text')) return;
      if ((event.ctrlKey || event.metaKey) && event.key.toLowerCase() === 'z') {
        event.preventDefault();
        if (event.shiftKey) this.store.redo();
        else this.store.undo();
      } else if ((event.ctrlKey || event.metaKey) && event.key.toLowerCase() === 'y') {
        event.preventDefault();
        this.store.redo();
      }
    });
    byId('random').addEventListener('click', () => {
      const spread = Number(byId<HTMLSelectElement>('random-spread').value);
      const group = byId<HTMLSelectElement>('random-group').value as LatentGroup;
      const seed = crypto.getRandomValues(new Uint32Array(1))[0];
      this.setCheckedCode(sampleCode(this.latents(), this.store.state.code, spread, group, seededUniform(seed), this.loadedModel?.sampler ?? null), 'The random body');
    });
    const density = byId<HTMLInputElement>('density');
    density.addEventListener('change', () => {
      const value = Number(density.value);
      const { low, high } = DENSITY_RANGE_KG_PER_M3;
      if (density.value !== '' && Number.isFinite(value) && value >= low && value <= high) this.store.setDensity(value);
      else {
        this.showNotice([`A density of ${density.value || 'nothing'} kg/m³ was not used: human bodies lie between ${low} and ${high} kg/m³`]);
        density.value = String(this.store.state.densityKgPerM3);
      }
    });

    document.querySelectorAll<HTMLButtonElement>('[data-view]').forEach((button) =>
      button.addEventListener('click', () => this.view.view(button.dataset.view as ViewDirection)));
    const opacity = byId<HTMLInputElement>('opacity');
    const setOpacity = (value: number): void => {
      opacity.value = String(value);
      byId('opacity-value').textContent = value.toFixed(2);
      this.view.setSkinOpacity(value);
    };
    opacity.addEventListener('input', () => setOpacity(Number(opacity.value)));
    document.querySelectorAll<HTMLButtonElement>('[data-opacity]').forEach((button) =>
      button.addEventListener('click', () => setOpacity(Number(button.dataset.opacity))));
    setOpacity(Number(opacity.value));
    const layers = (): void => this.view.setLayerVisibility({
      bones: byId<HTMLInputElement>('show-bones').checked, wrap: byId<HTMLInputElement>('show-wrap').checked });
    byId('show-bones').addEventListener('change', layers);
    byId('show-wrap').addEventListener('change', layers);
    // The decoded body again, with or without the collision step (a view choice: no undo step).
    byId('resolve-collisions').addEventListener('change', () => {
      if (this.scanPanel.active || !this.loadedModel) return;
      this.shownIsCurrent = false;
      this.bonesAreCurrent = false;
      this.client.decode(this.store.state.code);
    });
    layers();

    byId('export').addEventListener('click', () => void this.exportShown());
    byId('save-state').addEventListener('click', () => this.saveState());
    byId<HTMLInputElement>('load-state').addEventListener('change', (event) => {
      const input = event.target as HTMLInputElement;
      const file = input.files?.[0];
      if (file) void file.text().then((text) => this.loadState(text));
      input.value = '';
    });
    window.addEventListener('hashchange', () => this.followLink());
    byId('notice-close').addEventListener('click', () => this.showNotice([]));
  }

  /** Exports what is shown; bones are taken once they were warped into the body shown. */
  private async exportShown(): Promise<void> {
    if (!this.shown || !this.loadedModel) return;
    if (!this.bonesAreCurrent) await new Promise<void>((resolve) => this.boneWaiters.push(resolve));
    if (!this.shownBones) return;
    exportLayers({ skin: this.shown.skin, wrap: this.shown.wrap, bones: this.shownBones,
      faces: this.loadedModel.faces, boneFaces: this.loadedModel.boneFaces },
    byId<HTMLSelectElement>('export-layer').value as ExportLayer,
    byId<HTMLSelectElement>('export-format').value as ExportFormat, `tailorme-${this.store.state.sex}`);
  }

  private saveState(): void {
    const file = toStateFile(this.store.state, this.latents(), this.readoutsShown?.measurementsCm);
    downloadFile(`tailorme-${this.store.state.sex}-state.json`, JSON.stringify(file, null, 1), 'application/json');
  }

  /** A state file: refused with what is wrong (the body shown is kept), or checked and shown. */
  private loadState(text: string): void {
    try {
      const file = parseStateFile(text);
      const info = this.infos[file.sex];
      if (!info) throw new Error(`the ${file.sex} model is not available`);
      const { candidate, notes } = candidateFromStateFile(file, info.latents);
      this.applyOutsideState(file.sex, (latents) => checkBodyState(candidate, latents, 'The state file', this.store.state.densityKgPerM3), notes);
    } catch (error) {
      this.showNotice([`The state file was not used (${error instanceof Error ? error.message : String(error)}): the body shown is unchanged`]);
    }
  }

  private installHook(): void {
    const waitFor = (ready: () => boolean, waiters: (() => void)[]): Promise<void> => {
      if (this.failure) return Promise.reject(new Error(this.failure));
      if (ready()) return Promise.resolve();
      return new Promise((resolve, reject) => {
        waiters.push(resolve);
        this.failureListeners.push(reject);
      });
    };
    installTestHook({
      whenIdle: () => waitFor(() => this.isIdle, this.idleWaiters),
      whenBonesReady: () => waitFor(() => this.bonesAreCurrent, this.boneWaiters),
      state: () => this.store.state,
      readouts: () => this.readoutsShown,
      skinVertices: () => Array.from(this.shown?.skin ?? []),
      wrapVertices: () => Array.from(this.shown?.wrap ?? []),
      skeletonWrapVertices: () => {
        const wrap = this.shown?.wrap;
        const vertices = this.loadedModel?.skeletonWrapVertices;
        if (!wrap || !vertices) return [];
        return Array.from(vertices).flatMap((v) => [wrap[3 * v], wrap[3 * v + 1], wrap[3 * v + 2]]);
      },
      boneVertices: () => Array.from(this.shownBones ?? []),
      boneRegionE: () => Array.from(this.boneRegionE ?? []),
      lastCollisionStep: () => {
        const settled = this.settledShown;
        if (!settled) return null;
        return { skinVerticesMoved: settled.skinVerticesMoved, skinMaxMoveMm: settled.skinMaxMoveMm, wrapOutside: settled.wrapOutside,
          ms: settled.collisionMs, backend: settled.backend };
      },
      tape: () => {
        const tape = this.activeTape && this.shown?.tapes[this.activeTape];
        return tape ? { name: this.activeTape!, points: tape.hull.length / 2 } : null;
      },
      lastDecodeTimings: () => this.drawnTimings,
      pauseRendering: (paused) => this.view.setPaused(paused),
      meanCode: () => this.loadedModel?.info.mean_code.slice() ?? [],
      timeDecode: (code, until = 'drawn') => new Promise((resolve, reject) => {
        const shown = this.store.state.code;
        if (code.length === shown.length && code.every((value, i) => value === shown[i])) {
          // The store ignores an edit to the state it holds: no decode would come.
          reject(new Error('timeDecode: that code is the current state already'));
          return;
        }
        const started = performance.now();
        (until === 'drawn' ? this.decodeListeners : this.readoutListeners).push(() => resolve(performance.now() - started));
        this.store.setCode(code);
      }),
      info: () => ({ sex: this.store.state.sex, bytesFetched: this.loadedModel?.bytesFetched ?? 0,
        threads: this.loadedModel?.threads ?? 0, threadsNote: this.loadedModel?.threadsNote ?? '', firstBodyMs: this.firstBodyMs, decodes: this.decodes,
        framesRendered: this.view.framesRendered }),
      scan: this.scanPanel.testHook(),
    });
  }
}
