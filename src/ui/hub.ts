/** The one object the panels share: the body state (store), the model worker's client, the
 * view, the body shown and the signals. Panels build their own DOM around it and talk to one
 * another only through it; the model's lifecycle (load, switch, decode on edit) runs here. */
import { AssetError, fetchManifest, VerifiedAssets } from '../model/assets';
import { BodyModelClient } from '../model/bodyModelClient';
import { SEXES, type LatentInfo, type ModelInfo, type Sex } from '../model/bundleTypes';
import type { DecodedBody, LoadedModel } from '../model/protocol';
import type { BodyView } from '../view/bodyView';
import { DEFAULT_DENSITY_KG_PER_M3, type BodyState } from './bodyState';
import { BodyStore } from './bodyStore';
import { ShownBody } from './shownBody';
import { onLanguageChange, t } from './i18n';
import { createSignals } from './signals';
import { checkBodyState, type CheckedState } from './stateValidation';
import { WeightDial } from './weightDial';

/** Notes for the notice line, or a function that words them (worded again on a switch of
 * language, so a notice still shown follows the page's language). */
export type NoticeWords = readonly string[] | (() => readonly string[]);
const worded = (words: NoticeWords): readonly string[] => (typeof words === 'function' ? words() : words);

/** The scan flow as the hub sees it: while a fit is shown, the model's decodes become its person. */
export interface ScanMode {
  readonly active: boolean;
  /** Takes a decoded body; true when the scan flow shows its person instead. */
  interceptDecoded(body: DecodedBody, latest: boolean): boolean;
}

/** View choices the model worker's requests depend on (the view toolbar keeps them). */
export interface ViewOptions {
  /** The wrap is drawn: its normals come with the layers. */
  wrapShown: boolean;
  /** The bone phase first pushes the skin over the skeleton. */
  resolveCollisions: boolean;
}

export class AppHub {
  readonly signals = createSignals();
  readonly store: BodyStore;
  readonly model: BodyModelClient;
  readonly shown: ShownBody;
  readonly viewOptions: ViewOptions = { wrapShown: false, resolveCollisions: true };
  /** Set by the scan panel once mounted. */
  scan: ScanMode | null = null;
  /** The body's weight in % of its BMI, soft tissue only. */
  readonly weight: WeightDial = new WeightDial(this);
  /** The first state of a model just loaded (the link panel reads the page's link); the
   * default is the model's mean body. */
  startState: (info: ModelInfo) => BodyState = (info) =>
    ({ sex: info.sex, code: info.mean_code.slice(), densityKgPerM3: info.density_kg_per_m3 ?? DEFAULT_DENSITY_KG_PER_M3 });
  /** model.json of both sexes: a switch or an outside state needs the other model's codes. */
  readonly infos: Partial<Record<Sex, ModelInfo>> = {};
  private loaded: LoadedModel | null = null;
  private loadingSex: Sex | null = null;
  /** The error shown, if any: test-hook waits fail with it instead of hanging. */
  private failureText: string | null = null;
  private failureIsAsset = false;
  private failureListeners: ((error: Error) => void)[] = [];
  /** The wording of the notice and of the error shown, if they can be worded again. */
  private noticeWords: (() => readonly string[]) | null = null;
  private failureWords: (() => string) | null = null;

  constructor(readonly modelsUrl: string, readonly view: BodyView, sex: Sex) {
    this.store = new BodyStore({ sex, code: [], densityKgPerM3: DEFAULT_DENSITY_KG_PER_M3 });
    this.shown = new ShownBody({ view, store: this.store, signals: this.signals, modelIdle: () => this.model.idle,
      modelLoading: () => this.loadingSex !== null, clearPassingFailure: () => this.clearPassingFailure() });
    this.model = new BodyModelClient({
      ready: (model) => this.onReady(model),
      layers: (layers) => {
        if (!this.scanActive) this.shown.showLayers(layers);
      },
      wrapShown: () => this.viewOptions.wrapShown,
      decoded: (body, latest) => {
        if (!this.scan?.interceptDecoded(body, latest)) this.shown.showDecoded(body, latest);
      },
      wantsBones: () => !this.scanActive,
      resolvesCollisions: () => this.viewOptions.resolveCollisions,
      bones: (bones) => {
        if (!this.scanActive) this.shown.showBones(bones);
      },
      error: (message, file) => this.fail(message, file),
    }, modelsUrl);
    this.store.subscribe((state, previous) => this.onStateChange(state, previous));
    onLanguageChange(() => {
      if (this.noticeWords) this.signals.notice.dispatch(this.noticeWords());
      if (this.failureText !== null && this.failureWords) {
        this.failureText = this.failureWords();
        this.signals.error.dispatch(this.failureText);
      }
    });
  }

  /** Loads the model descriptions and the store's model. */
  start(): void {
    void this.loadInfos();
    this.loadModel(this.store.state.sex);
  }

  get loadedModel(): LoadedModel | null {
    return this.loaded;
  }

  /** No model is ready yet, or another is loading. */
  get modelPending(): boolean {
    return !this.loaded || this.loadingSex !== null;
  }

  get scanActive(): boolean {
    return this.scan?.active ?? false;
  }

  get failure(): string | null {
    return this.failureText;
  }

  latents(): readonly LatentInfo[] {
    return this.loaded?.info.latents ?? [];
  }

  /** Shows notes on the notice line (none hides it). */
  notice(notes: NoticeWords): void {
    this.noticeWords = typeof notes === 'function' ? notes : null;
    this.signals.notice.dispatch(worded(notes));
  }

  /** Shows an error; `file`: a model asset is missing or broken (it holds until a model loads). */
  fail(message: string | (() => string), file?: string): void {
    // The asset's own message comes from the model worker, in English; the catalog words the rest.
    const words = typeof message === 'function' ? message : file ? () => t('page.modelUnusable', { file, message }) : null;
    this.failureWords = words;
    this.failureText = words ? words() : String(message);
    this.failureIsAsset = file !== undefined;
    this.signals.error.dispatch(this.failureText);
    for (const reject of this.failureListeners.splice(0)) reject(new Error(this.failureText));
  }

  /** Calls back with the next error shown. */
  onFailure(reject: (error: Error) => void): void {
    this.failureListeners.push(reject);
  }

  /** Another model (sex): a switch that is one undo step, its code the model's mean. */
  switchModel(sex: Sex): void {
    const info = this.infos[sex];
    if (sex === this.store.state.sex) return;
    if (!info) {
      this.fail(() => t(sex === 'female' ? 'page.femaleModelNotLoaded' : 'page.maleModelNotLoaded'));
      return;
    }
    this.signals.modelChanging.dispatch();
    this.store.setSex(sex, info.mean_code);
  }

  /** The decoded body again, after a view choice it depends on changed (no undo step). */
  redecode(): void {
    if (this.scanActive || !this.loaded) return;
    this.shown.stale();
    this.model.decode(this.store.state.code);
  }

  /** A state from a link or a file: checked against its model's latents, then one undo step. */
  applyOutsideState(sex: Sex, check: (latents: readonly LatentInfo[]) => CheckedState, notes: NoticeWords): void {
    const info = this.infos[sex];
    if (!info) {
      this.notice(() => [t(sex === 'female' ? 'notes.femaleNotLoaded' : 'notes.maleNotLoaded')]);
      return;
    }
    // The check is pure: run again, it words its notes in the language of the moment.
    const checked = check(info.latents);
    if (!checked.state) {
      this.notice(() => [...check(info.latents).notes.map((note, i) => (i === 0 ? t('notes.noteUnchanged', { note }) : note)), ...worded(notes)]);
      return;
    }
    if (checked.state.sex !== this.store.state.sex) this.signals.modelChanging.dispatch();
    this.store.setState(checked.state);
    this.notice(() => [...check(info.latents).notes, ...worded(notes)]);
  }

  /** A code from inside the app (a fit, a random sample) through the same check as a link. */
  setCheckedCode(code: readonly number[], what: string | (() => string)): void {
    const { sex, densityKgPerM3 } = this.store.state;
    const latents = this.latents();
    const notes = (): string[] => checkBodyState({ sex, code, densityKgPerM3 }, latents, typeof what === 'function' ? what() : what).notes;
    const checked = checkBodyState({ sex, code, densityKgPerM3 }, latents, typeof what === 'function' ? what() : what);
    if (!checked.state) {
      this.notice(notes);
      return;
    }
    if (checked.notes.length > 0) this.notice(notes);
    this.store.setCode(checked.state.code);
  }

  private async loadInfos(): Promise<void> {
    try {
      const verified = new VerifiedAssets(this.modelsUrl, await fetchManifest(this.modelsUrl));
      await Promise.all(SEXES.map(async (sex) => {
        this.infos[sex] = await verified.json<ModelInfo>(`${sex}/model.json`);
      }));
    } catch (error) {
      if (error instanceof AssetError) this.fail(error.message, error.file);
      else this.fail(String(error));
    }
  }

  private loadModel(sex: Sex): void {
    this.loadingSex = sex;
    this.shown.awaitingModel();
    this.signals.modelLoading.dispatch(sex);
    this.model.load(sex);
  }

  private onReady(model: LoadedModel): void {
    if (model.sex !== this.loadingSex) return;
    this.loadingSex = null;
    // A failure of an earlier step no longer holds once a model loads (a later body is
    // processed afresh); a broken asset's message stays.
    this.clearPassingFailure();
    this.loaded = model;
    this.infos[model.sex] = model.info;
    this.view.setTopology({ vertexCount: model.info.vertex_count, faces: model.faces,
      boneVertexCount: model.boneVertexCount, boneFaces: model.boneFaces }, model.templateBones);
    this.shown.modelLoaded(model.templateBones);
    this.signals.modelLoaded.dispatch(model);
    const state = this.store.state;
    if (state.code.length !== model.info.latents.length) {
      this.store.replace(this.startState(model.info));
    } else {
      this.signals.stateApplied.dispatch(state);
      this.model.decode(state.code);
    }
  }

  private onStateChange(state: BodyState, previous: BodyState): void {
    this.shown.stale();
    if (state.sex !== previous.sex || state.sex !== this.loaded?.sex) {
      if (this.loadingSex !== state.sex) this.loadModel(state.sex);
      return;
    }
    // The worker starts decoding before the sliders are redrawn (that DOM work then overlaps it).
    if (state.code !== previous.code) this.model.decode(state.code);
    this.signals.stateApplied.dispatch(state);
    if (state.code === previous.code) this.shown.remeasured();
  }

  /** A later body decoded and shown: an error of an earlier step no longer holds (a missing or
   * corrupt asset does, until a model loads). */
  private clearPassingFailure(): void {
    if (this.failureText === null || this.failureIsAsset) return;
    this.failureText = null;
    this.signals.errorCleared.dispatch();
  }
}
