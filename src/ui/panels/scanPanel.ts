/** The "Fit a scan" panel: pick or drop a scan (or try an example), fit the model to it in a
 * worker with progress and cancel, then edit the person: every later decode of the app is
 * turned into the delta-edited scan (Eq. 11) with the post-processing of Section 5. A
 * registered scan (the template's vertices in order) is fitted as it is; any other (a raw scan
 * of its own topology, units, axes and pose) is read and placed in the scan worker, its
 * placement shown with one-click corrections, then registered and fitted in the model worker
 * at once. The panel owns no body state: it sets the fitted code through the host (the app's
 * store) and hands bodies to the host to show. A refused file, a failure or a cancel at any
 * stage leaves the current body untouched. */
import type { LatentInfo, Sex } from '../../model/bundleTypes';
import type { DecodedBody } from '../../model/protocol';
import { ScanClient, StagedScanError, type PlacedScanResult } from '../../scan/scanClient';
import { MAX_RAW_SCAN_BYTES } from '../../scan/raw/rawScan';
import type { PlacementCorrections } from '../../scan/raw/placement';
import { RegistrationRefused, type RegistrationStage } from '../../fit/registration/registrationTypes';
import { ScanError, type ScanErrorReason } from '../../scan/scanError';
import type { ImportedScan } from '../../scan/importScan';
import type { PlacementSummary } from '../../scan/rawImport';
import { parseExampleList, type ExampleScan } from '../../scan/examples';
import type { ScanSessionClient } from '../../fit/scanSessionClient';
import { ScanAuditClient } from '../../fit/scanAuditClient';
import { skeletonErrorMm } from '../../fit/skeletonError';
import type { FitSummary, PersonAsk, PersonBody } from '../../fit/scanSessionProtocol';
import { ALL_STEPS, type FixedLayer, type PostprocessSteps } from '../../postprocess/postprocessLayers';
import { sampleCode, seededUniform, type CodeSampler } from '../../model/latentSpace';
import { describeFitQuality } from '../fitQuality';
import type { RawScanPlacementReport, RawScanRegisterReport, ScanFitReport, ScanTestHook } from '../testHook';
import type { AppHub } from '../hub';
import { formatCount, formatFixed, onLanguageChange, t } from '../i18n';
import { element, translated, translatedAttribute } from './dom';
import { ScanFitView, type ComparisonHost, type Display } from './scanFitView';
import { RawScanView } from './rawScanView';
import { refusalReason } from './refusalWords';
import './scanPanel.css';

export interface ScanPanelHost extends ComparisonHost {
  readonly modelsUrl: string;
  /** The scan session, in the model's own worker. */
  scanSession(): ScanSessionClient;
  sex(): Sex;
  code(): readonly number[];
  latents(): readonly LatentInfo[];
  /** Random bodies with the codes' correlation (null: latent by latent). */
  sampler(): CodeSampler | null;
  /** Sets the code through the store (an undoable edit). */
  setCode(code: readonly number[]): void;
  /** Shows a person body (skin, wrap, bones, readouts). */
  show(person: PersonBody, latest: boolean): void;
  /** Scan mode ended: show the model's own body for the current code again. */
  release(): void;
}

const STEP_LABELS: Record<keyof PostprocessSteps, string> = {
  symmetrize: 'scan.stepSymmetrize', smooth: 'scan.stepSmooth', stitchHead: 'scan.stepStitchHead', pushOut: 'scan.stepPushOut',
};

/** Each reason a scan is refused for, in the catalog's words (the details stay the scan worker's). */
const REFUSALS: Record<ScanErrorReason, string> = {
  'too-large': 'scan.reason.too-large', empty: 'scan.reason.empty', 'binary-garbage': 'scan.reason.binary-garbage',
  'text-encoding': 'scan.reason.text-encoding', 'unknown-format': 'scan.reason.unknown-format', malformed: 'scan.reason.malformed',
  truncated: 'scan.reason.truncated', 'vertex-count': 'scan.reason.vertex-count', 'vertex-order': 'scan.reason.vertex-order',
  'face-index': 'scan.reason.face-index', 'non-finite': 'scan.reason.non-finite', 'implausible-size': 'scan.reason.implausible-size',
};

const UNIT_NAMES: Record<ImportedScan['unit'], string> = { m: 'scan.unitsM', cm: 'scan.unitsCm', mm: 'scan.unitsMm' };

/** How a scan was read (its units, height, mirroring and placing) in the page's language. */
function describeReading(scan: ImportedScan): string {
  const placed = scan.turnedDegrees < 0.5 && scan.movedM < 0.005 ? t('scan.inFrame')
    : t('scan.aligned', { degrees: formatFixed(scan.turnedDegrees, 1), cm: formatFixed(scan.movedM * 100, 1) });
  return t('scan.readAs', { unit: t(UNIT_NAMES[scan.unit]), height: formatFixed(scan.heightM * 100, 1),
    mirrored: scan.mirrored ? t('scan.mirroredBack') : '', placed });
}

/** The stages a scan goes through, as the progress line names them. */
type RunStage = 'reading' | 'placing' | RegistrationStage | 'fitting';

const STAGE_WORDS: Record<RunStage, string> = {
  reading: 'scan.rawStageReading', placing: 'scan.rawStagePlacing', indexing: 'scan.rawStageIndexing',
  'pose-and-shape': 'scan.rawStagePoseAndShape', detail: 'scan.rawStageDetail', distances: 'scan.rawStageDistances',
  fitting: 'scan.rawStageFitting',
};

/** The stage a refusal of the test hook names. */
const REPORT_STAGE: Record<RunStage, 'reading' | 'placing' | 'registering'> = {
  reading: 'reading', placing: 'placing', indexing: 'registering', 'pose-and-shape': 'registering', detail: 'registering',
  distances: 'registering', fitting: 'registering',
};

/** A fit whose model was switched while it ran. */
class StaleFit extends Error {
  constructor(readonly file: string, sex: Sex) {
    super(t(sex === 'female' ? 'scan.staleFemaleToMale' : 'scan.staleMaleToFemale', { name: file }));
  }
}

/** The test hook's words for a placement. */
function placementReport(summary: PlacementSummary): RawScanPlacementReport {
  return { rotation: [...summary.rotation], scale: summary.scale, mirrored: summary.mirrored, translation: [...summary.translation],
    unit: summary.unit, up: summary.up, facing: summary.facing, confident: summary.confident };
}

export class ScanPanel {
  private readonly root = element('section', { className: 'scan-panel' });
  private readonly status = element('p', { className: 'scan-status', role: 'status' });
  private readonly errorLine = element('p', { className: 'scan-error', role: 'alert', hidden: true });
  private readonly progress = element('progress', { max: 100, value: 0, hidden: true });
  private readonly cancel = translated('button', 'scan.cancel', { type: 'button', hidden: true });
  private readonly fitView: ScanFitView;
  private faces: Uint32Array | null = null;
  private readonly leave = translated('button', 'scan.leave', { type: 'button', hidden: true });
  private readonly examplesSelect = translatedAttribute(element('select'), 'aria-label', 'scan.exampleScan');
  private readonly exampleButton = translated('button', 'scan.tryExample', { type: 'button', disabled: true });
  /** The status and error lines' words, kept so that a switch of language rewrites them. */
  private statusWords: () => string = () => '';
  private errorWords: () => string = () => '';
  private readonly fileInput = element('input', { type: 'file',
    accept: '.obj,.ply,.stl,.gltf,.glb,model/obj,model/stl,model/gltf+json,model/gltf-binary,application/octet-stream' });
  private readonly rawView: RawScanView;
  private scanClient: ScanClient | null = null;
  private session: ScanSessionClient | null = null;
  private examples: ExampleScan[] = [];
  private steps: PostprocessSteps = { ...ALL_STEPS };
  private display: Display = 'edited';
  private fittedCode: Float32Array | null = null;
  private fitSex: Sex | null = null;
  private lastPerson: PersonBody | null = null;
  /** Whether a decode since the fit became the person (the worker then holds its decoding). */
  private personDecoded = false;
  /** The bench's audit worker, started by the test hook's first audit. */
  private auditor: ScanAuditClient | null = null;
  private busy = false;
  /** The file being read or fitted (named when another is dropped meanwhile). */
  private busyName = '';
  /** Counts model switches: a fit started under an older count belongs to another model and
   * is dropped, never drawn. */
  private modelEpoch = 0;
  /** Timings of the last file read → fitted person (for the test hook). */
  private lastFitReport: ScanFitReport | null = null;
  /** The last raw scan's outcome (for the test hook). */
  private lastRegisterReport: { file: string; report: RawScanRegisterReport } | null = null;
  /** The placement the running registration started from (for the test hook's report). */
  private placementOfRun: PlacementSummary | null = null;
  /** The stage of the run in progress, for its progress line and its cancel. */
  private stage: RunStage | null = null;
  private cancelRequested = false;
  /** Whether the fitted scan was a raw scan registered here (so it has a pose to be shown in). */
  private rawFitted = false;
  /** The raw scan the scan worker holds, for corrections. */
  private rawName = '';

  constructor(private readonly host: ScanPanelHost) {
    this.fitView = new ScanFitView(host, (display) => this.setDisplay(display));
    this.rawView = new RawScanView({ correct: (corrections) => void this.correct(corrections), showPosed: () => this.refresh() });
    this.build();
    void this.loadExamples();
    onLanguageChange(() => {
      this.status.textContent = this.statusWords();
      if (!this.errorLine.hidden) this.errorLine.textContent = this.errorWords();
      this.writeExamples();
    });
  }

  /** Scan mode: a fit exists for the model now loaded, so decodes become the edited person. */
  get active(): boolean {
    return this.fittedCode !== null && this.fitSex === this.host.sex();
  }

  mount(container: HTMLElement): void {
    container.append(this.root);
  }

  /** The host is about to switch the model (sex): a running fit is cancelled and its result
   * dropped, and scan mode ends (the fitted code belongs to the other model). */
  modelChanging(): void {
    this.modelEpoch++;
    if (this.busy) this.session?.cancelFit();
    if (this.fittedCode) this.endScanMode(() => t('scan.endedSwitched'), false);
  }

  /** Called with every decoded body; returns true when the panel shows the person instead. */
  interceptDecoded(_body: DecodedBody, latest: boolean): boolean {
    if (!this.active) return false;
    this.personDecoded = true;
    void this.requestPerson(latest);
    return true;
  }

  private build(): void {
    const dropText = element('span');
    const writeDropText = (): void => {
      dropText.textContent = t('scan.dropText', { count: formatCount(13_348) });
    };
    writeDropText();
    onLanguageChange(writeDropText);
    // Dropping is for pointers; keyboards reach the same file chooser through its input.
    const drop = translatedAttribute(element('div', { className: 'scan-drop', role: 'group' }, dropText,
      element('label', { className: 'file-button' }, translated('span', 'scan.chooseFile'), this.fileInput)), 'aria-label', 'scan.dropLabel');
    drop.addEventListener('dragover', (event) => {
      event.preventDefault();
      drop.classList.add('over');
    });
    drop.addEventListener('dragleave', () => drop.classList.remove('over'));
    drop.addEventListener('drop', (event) => {
      event.preventDefault();
      drop.classList.remove('over');
      const file = event.dataTransfer?.files?.[0];
      if (file) void this.loadFile(file.name, () => file.arrayBuffer(), file.size);
    });
    this.fileInput.addEventListener('change', () => {
      const file = this.fileInput.files?.[0];
      this.fileInput.value = '';
      if (file) void this.loadFile(file.name, () => file.arrayBuffer(), file.size);
    });
    this.exampleButton.addEventListener('click', () => {
      const example = this.examples[Number(this.examplesSelect.value)];
      if (example) void this.loadExample(example);
    });
    this.cancel.addEventListener('click', () => this.cancelRun());
    this.leave.addEventListener('click', () => this.leaveScanMode());

    const stepsGroup = element('fieldset', { className: 'scan-steps' }, translated('legend', 'scan.postprocessing'));
    for (const key of Object.keys(STEP_LABELS) as (keyof PostprocessSteps)[]) {
      const input = element('input', { type: 'checkbox', checked: this.steps[key], id: `scan-step-${key}` });
      input.addEventListener('change', () => {
        this.steps = { ...this.steps, [key]: input.checked };
        this.refresh();
      });
      stepsGroup.append(element('label', {}, input, ' ', translated('span', STEP_LABELS[key])));
    }
    this.root.append(
      translated('h2', 'scan.heading'),
      translated('p', 'scan.privacy', { className: 'note' }),
      drop,
      element('div', { className: 'scan-examples' }, this.examplesSelect, this.exampleButton),
      this.status, this.errorLine,
      element('div', { className: 'scan-progress' }, this.progress, this.cancel),
      ...this.rawView.elements, ...this.fitView.elements, stepsGroup, this.leave);
  }

  private async loadExamples(): Promise<void> {
    try {
      const response = await fetch(`${this.host.modelsUrl}../examples/examples.json`, { cache: 'no-cache' });
      if (!response.ok) throw new Error(String(response.status));
      this.examples = parseExampleList(await response.json());
    } catch {
      this.examples = [];
    }
    this.exampleButton.disabled = this.examples.length === 0;
    this.writeExamples();
  }

  /** The example list in the page's language (the choice made is kept). */
  private writeExamples(): void {
    const chosen = this.examplesSelect.value;
    const text = ({ label, sex, units }: ExampleScan): string => {
      if (!sex) return label;
      const female = sex === 'female';
      return units ? t(female ? 'scan.exampleFemaleUnits' : 'scan.exampleMaleUnits', { label, units })
        : t(female ? 'scan.exampleFemale' : 'scan.exampleMale', { label });
    };
    this.examplesSelect.replaceChildren(...this.examples.map((e, i) => element('option', { value: String(i), textContent: text(e) })));
    if (this.examples.length === 0) this.examplesSelect.append(element('option', { textContent: t('scan.noExamples') }));
    else if (chosen) this.examplesSelect.value = chosen;
  }

  private async loadExample(example: ExampleScan): Promise<void> {
    if (example.sex && example.sex !== this.host.sex()) {
      const { label } = example;
      this.showError(() => t(example.sex === 'female' ? 'scan.exampleWrongFemale' : 'scan.exampleWrongMale', { label }));
      return;
    }
    await this.loadFile(example.file, async () => {
      const response = await fetch(`${this.host.modelsUrl}../examples/${example.file}`, { cache: 'no-cache' });
      if (!response.ok) throw new ScanError('empty', t('scan.exampleMissing', { file: example.file, status: String(response.status) }));
      return response.arrayBuffer();
    });
  }

  private showError(words: () => string): void {
    this.errorWords = words;
    this.errorLine.textContent = words();
    this.errorLine.hidden = false;
  }

  private setStatus(words: () => string): void {
    this.statusWords = words;
    this.status.textContent = words();
  }

  private setBusy(busy: boolean, name = ''): void {
    this.busy = busy;
    this.busyName = name;
    this.exampleButton.disabled = busy || this.examples.length === 0;
    this.fileInput.disabled = busy;
    this.progress.hidden = !busy;
    this.cancel.hidden = !busy;
    this.rawView.setEnabled(!busy);
  }

  /** Stops the run at its stage: the scan worker's reading or placing (the worker is ended,
   * and the raw scan it held with it), else the registration or fit in the model worker. */
  private cancelRun(): void {
    if (!this.busy) return;
    this.cancelRequested = true;
    if (this.stage === 'reading' || this.stage === 'placing') {
      this.scanClient?.dispose();
      this.scanClient = null;
    }
    this.session?.cancelFit();
  }

  /** A cancel asked between two stages stops the run there. */
  private stopIfCancelled(): void {
    if (this.cancelRequested) throw new Error('cancelled');
  }

  /** The progress line of a stage (0–1 within it). */
  private showStage(name: string, stage: RunStage, fraction: number, medianMm = Number.NaN): void {
    this.stage = stage;
    this.progress.max = 100;
    this.progress.value = Math.round(100 * Math.min(1, Math.max(0, fraction)));
    const words = { name, stage: t(STAGE_WORDS[stage]), percent: formatFixed(100 * fraction, 0) };
    this.setStatus(() => (Number.isFinite(medianMm) ? t('scan.rawProgressMm', { ...words, mm: formatFixed(medianMm, 1) })
      : t('scan.rawProgress', words)));
  }

  /** Places the raw scan the worker holds again with `corrections` and registers it again. */
  private async correct(corrections: PlacementCorrections): Promise<void> {
    const client = this.scanClient;
    if (this.busy || !client?.hasRawScan) return;
    const name = this.rawName;
    await this.run(name, async (sex, stillCurrent) => {
      const started = performance.now();
      this.showStage(name, 'placing', 0);
      const placed = await client.place(corrections, (stage, fraction) => this.showStage(name, stage, fraction));
      stillCurrent();
      await this.registerPlaced(placed, sex, stillCurrent, started);
    });
  }

  /** Read → parse or read raw and place (scan worker) → register and fit, or fit (model
   * worker) → show. Any refusal leaves the body as it was. `size`: the file's, known before
   * reading it (a file too big for a raw scan is refused unread). */
  private async loadFile(name: string, read: () => Promise<ArrayBuffer>, size?: number): Promise<void> {
    if (!this.busy && size !== undefined && size > MAX_RAW_SCAN_BYTES) {
      const mb = formatFixed(size / 1024 / 1024, 1);
      this.showError(() => t('scan.rawTooLarge', { name, mb, limit: formatCount(MAX_RAW_SCAN_BYTES / 1024 / 1024) }));
      this.lastRegisterReport = { file: name, report: { refused: true, stage: 'reading', reason: 'too-large', message: this.errorLine.textContent } };
      return;
    }
    await this.run(name, async (sex, stillCurrent) => {
      this.showStage(name, 'reading', 0);
      if (!this.session) {
        this.session = this.host.scanSession();
        this.session.editDecodes({ ask: (code) => this.personAsk(code), shown: (person, latest) => {
          this.personDecoded = true;
          this.showPerson(person, latest);
        } });
      }
      this.scanClient ??= new ScanClient();
      const client = this.scanClient;
      const [bytes, ready] = await Promise.all([read(), this.session.load(sex)]);
      stillCurrent();
      this.stopIfCancelled();
      this.faces = ready.faces;
      const loadedAt = performance.now();
      const outcome = await client.import(name, bytes, ready.meanSkin, ready.faces, (stage, fraction) => this.showStage(name, stage, fraction));
      stillCurrent();
      if (outcome.kind === 'raw') {
        this.rawName = name;
        await this.registerPlaced(outcome, sex, stillCurrent, loadedAt);
        return;
      }
      const { scan } = outcome;
      const importMs = performance.now() - loadedAt;
      this.stage = 'fitting';
      this.setStatus(() => t('scan.fitting', { name, units: describeReading(scan) }));
      const fit = await this.fit(scan, sex, stillCurrent);
      this.lastFitReport = { file: name, importMs, fit, toPersonMs: performance.now() - loadedAt };
    });
  }

  /** One run of the panel (a file, or a correction): busy while it lasts, every refusal worded
   * and reported, the body shown kept on any of them. */
  private async run(name: string, work: (sex: Sex, stillCurrent: () => void) => Promise<void>): Promise<void> {
    if (this.busy) {
      const busy = this.busyName;
      this.showError(() => t('scan.busy', { name, busy }));
      return;
    }
    this.errorLine.hidden = true;
    this.cancelRequested = false;
    this.stage = 'reading';
    this.setBusy(true, name);
    this.progress.removeAttribute('value');
    const sex = this.host.sex();
    const epoch = this.modelEpoch;
    const stillCurrent = (): void => {
      if (epoch !== this.modelEpoch) throw new StaleFit(name, sex);
    };
    try {
      await work(sex, stillCurrent);
    } catch (error) {
      // A run cancelled by a switch of the model is dropped as stale, whatever stage it was at.
      this.refused(name, sex, epoch !== this.modelEpoch ? new StaleFit(name, sex) : error);
    } finally {
      this.stage = null;
      this.setBusy(false);
    }
  }

  /** Words a run's refusal or failure; the body shown stays as it was. */
  private refused(name: string, sex: Sex, error: unknown): void {
    if (error instanceof StaleFit) {
      const { file } = error;
      this.showError(() => new StaleFit(file, sex).message);
      this.setStatus(() => '');
      return;
    }
    const stage: RunStage = this.stage ?? 'reading';
    const message = error instanceof Error ? error.message : String(error);
    const cancelled = this.cancelRequested || (error instanceof RegistrationRefused && error.reason === 'cancelled');
    const reason = cancelled ? 'cancelled' : error instanceof ScanError || error instanceof RegistrationRefused ? error.reason : 'failed';
    const reportStage = error instanceof StagedScanError ? error.stage : REPORT_STAGE[stage];
    const placement = reportStage === 'registering' && this.placementOfRun ? placementReport(this.placementOfRun) : undefined;
    this.lastRegisterReport = { file: name, report: { refused: true, stage: reportStage, reason, message, placement } };
    // A scan's refusal is worded where it is found (the scan worker, registration; in English):
    // the reason's own words come from the catalog, the details as they were given.
    if (cancelled) {
      const stageKey = STAGE_WORDS[stage];
      this.showError(() => t('scan.rawCancelled', { name, stage: t(stageKey) }));
    } else if (error instanceof StagedScanError && error.stage === 'placing') {
      const scanReason = error.reason;
      this.showError(() => t('scan.rawCannotPlace', { name, message, reason: t(REFUSALS[scanReason]) }));
    } else if (error instanceof ScanError) {
      const scanReason = error.reason;
      this.showError(() => t('scan.cannotUse', { name, message, reason: t(REFUSALS[scanReason]) }));
    } else if (error instanceof RegistrationRefused) {
      const key = error.reason === 'too-partial' ? 'scan.rawRefusedPartial' : 'scan.rawRefusedNotBody';
      const { figure } = error;
      this.showError(() => t(key, { message: refusalReason(message, figure) }));
    } else if (reportStage === 'registering') this.showError(() => t('scan.rawCannotRegister', { name, message }));
    else this.showError(() => t('scan.cannotFit', { name, message }));
    const active = this.active;
    this.setStatus(() => (active ? t('scan.stillPrevious') : ''));
  }

  /** Shows how a raw scan was placed, then registers it and fits its skin in the model worker,
   * and shows the person with the scan's distances. `started`: when the file's bytes (or the
   * correction) were in hand. */
  private async registerPlaced(placed: PlacedScanResult, sex: Sex, stillCurrent: () => void, started: number): Promise<void> {
    const session = this.session!;
    const { name, summary } = placed;
    this.placementOfRun = summary;
    this.rawView.showPlacement(summary);
    this.stopIfCancelled();
    const pointCount = placed.points.length / 3;
    this.showStage(name, 'indexing', 0);
    const { registration, fit, person, points } = await session.register(placed.points, placed.faces, this.steps,
      (p) => this.showStage(name, p.stage, p.fraction, p.scanToModelMm),
      (step, maxSteps, lossMm) => {
        this.stage = 'fitting';
        this.progress.max = maxSteps;
        this.progress.value = step;
        this.setStatus(() => t('scan.rawFittingStep', { name, step: formatCount(step), mm: formatFixed(lossMm, 2) }));
      });
    stillCurrent();
    this.showFitted(fit, person, sex, summary.heightM, () => t('scan.rawRegistered', { name, points: formatCount(pointCount) }));
    this.rawFitted = true;
    this.rawView.showRegistration({ points, scanToModelMm: registration.scanToModelMm, medianMm: registration.scanToModelMedianMm,
      p90Mm: registration.scanToModelP90Mm, coverage: registration.coverage });
    const ms = registration.stageMs;
    this.lastRegisterReport = { file: name, report: {
      refused: false, msToShown: performance.now() - started,
      stageMs: { reading: placed.readMs, placing: placed.placeMs, indexing: ms.indexing, poseAndShape: ms['pose-and-shape'], detail: ms.detail,
        distances: ms.distances, fitting: fit.fitMs },
      placement: placementReport(summary),
      registeredRestSkin: Array.from(registration.restSkin),
      scanToModelMm: { median: registration.scanToModelMedianMm, p90: registration.scanToModelP90Mm },
      coverage: registration.coverage, fitMaeMm: fit.maeMm, scanPointCount: pointCount,
    } };
  }

  private async fit(scan: ImportedScan, sex: Sex, stillCurrent: () => void): Promise<FitSummary> {
    const session = this.session!;
    this.progress.value = 0;
    const { fit, person } = await session.fit(scan.skin, this.steps, (step, maxSteps, lossMm) => {
      this.progress.max = maxSteps;
      this.progress.value = step;
      this.setStatus(() => t('scan.fittingStep', { name: scan.name, units: describeReading(scan), step: formatCount(step), mm: formatFixed(lossMm, 2) }));
    });
    // A fit that ended after a model switch is of the other model's code: dropped, not drawn.
    stillCurrent();
    this.rawView.hide();
    this.rawFitted = false;
    // The scan's notes (mirrored, faces ignored) are worded by the scan worker, in English.
    this.showFitted(fit, person, sex, scan.heightM, () => [t('scan.fitted', { name: scan.name, units: describeReading(scan) }), ...scan.notes].join(' '));
    return fit;
  }

  /** A fit kept: scan mode on, its figures and quality shown, the person shown and its code set. */
  private showFitted(fit: FitSummary, person: PersonBody, sex: Sex, heightM: number, status: () => string): void {
    this.fittedCode = fit.code;
    this.fitSex = sex;
    this.personDecoded = false;
    this.lastPerson = person;
    this.setStatus(status);
    const latents = this.host.latents();
    this.fitView.showFit(fit, () => describeFitQuality({ maeMm: fit.maeMm, code: fit.code, latents, sex, heightM }));
    this.leave.hidden = false;
    this.host.show(person, true);
    this.updateExtras(person);
    this.host.setCode(Array.from(fit.code));
  }

  /** The test hook's view of the panel (window.__tailorme.scan): example fits and files through
   * the same path as the button and the file chooser, and the worker's audit of post-processing. */
  testHook(): ScanTestHook {
    const fitted = async (name: string, load: () => Promise<void>): Promise<ScanFitReport> => {
      this.lastFitReport = null;
      await load();
      const report = this.lastFitReport as ScanFitReport | null; // set by loadFile's flow
      if (!report || report.file !== name) throw new Error(this.errorLine.textContent || `${name} was not fitted`);
      return report;
    };
    return {
      fitExample: async (file) => {
        const example = this.examples.find((e) => e.file === file);
        if (!example) throw new Error(`no example ${file} (examples.json lists ${this.examples.map((e) => e.file).join(', ')})`);
        return fitted(file, () => this.loadExample(example));
      },
      fitFile: (name, bytes) => fitted(name, () => this.loadFile(name, () => Promise.resolve(bytes))),
      registerFile: async (name, bytes) => {
        this.lastRegisterReport = null;
        await this.loadFile(name, () => Promise.resolve(bytes), bytes.byteLength);
        const outcome = this.lastRegisterReport as { file: string; report: RawScanRegisterReport } | null; // set by the run
        if (!outcome || outcome.file !== name) {
          throw new Error(this.errorLine.hidden ? `${name} is a registered scan: it was fitted, not registered` : this.errorLine.textContent ?? '');
        }
        return outcome.report;
      },
      skeletonErrorMm: async (truthSkin, truthWrap, vertices) => {
        const scanSkin = this.lastPerson?.scanSkin;
        if (!this.active || !this.fittedCode || !scanSkin) throw new Error('no fitted scan (fit one first)');
        this.auditor ??= new ScanAuditClient(this.host.modelsUrl);
        const decoded = await this.auditor.decode(this.host.sex(), this.fittedCode.slice());
        return skeletonErrorMm({ decoded, scanSkin, truthSkin, truthWrap, vertices });
      },
      lastPerson: () => (this.lastPerson ? { postprocessMs: this.lastPerson.postprocessMs,
        postprocessStepsMs: { ...this.lastPerson.postprocessStepsMs } } : null),
      randomCodes: (count, spread, seed, group = 'all', base) => {
        const latents = this.host.latents();
        const kept = base ?? latents.map((l) => l.mean);
        return Array.from({ length: count }, (_, k) => sampleCode(latents, kept, spread, group, seededUniform(seed + k), this.host.sampler()));
      },
      audit: async (codes, fixedLayer, racePushOut = 0) => {
        if (!this.session) throw new Error('no scan session yet (fit an example first)');
        this.auditor ??= new ScanAuditClient(this.host.modelsUrl);
        const sex = this.host.sex();
        const person = this.lastPerson;
        const bodies = codes ? await this.auditor.codes(sex, Float32Array.from(codes.flat()), fixedLayer)
          : person ? await this.auditor.person(sex, person.skin, person.wrap) : [];
        if (racePushOut <= 0) return { bodies, race: null };
        if (!person || !this.fittedCode) throw new Error('no push-out to time (edit the person first)');
        const code = Float32Array.from(this.host.code());
        const edit = { scanSkin: person.scanSkin, fittedCode: this.fittedCode, code, steps: this.steps, fixedLayer: this.fixedLayer(code) };
        return { bodies, race: await this.auditor.race(sex, edit, racePushOut) };
      },
    };
  }

  /** Soft-tissue-only edits keep the inferred skeleton fixed; anything else keeps the scan's skin. */
  private fixedLayer(code: ArrayLike<number> = this.host.code()): FixedLayer {
    const latents = this.host.latents();
    let skeletonChanged = false, softChanged = false;
    latents.forEach((latent, i) => {
      if (Math.abs(code[i] - (this.fittedCode?.[i] ?? code[i])) < 1e-7) return;
      if (latent.group === 'soft') softChanged = true;
      else skeletonChanged = true;
    });
    return softChanged && !skeletonChanged ? 'wrap' : 'skin';
  }

  /** How the decoding of `code` becomes the person shown (null outside scan mode). */
  private personAsk(code: ArrayLike<number>): PersonAsk | null {
    if (!this.active) return null;
    return { steps: this.steps, fixedLayer: this.fixedLayer(code), show: this.display === 'scan' ? 'scan' : 'edited',
      posed: this.rawFitted && this.rawView.posed };
  }

  /** The person of the model worker's last decoding, derived again (display or steps changed). */
  private async requestPerson(latest: boolean): Promise<void> {
    const ask = this.personAsk(this.host.code());
    if (!this.session || !ask) return;
    const epoch = this.modelEpoch;
    const person = await this.session.person(ask);
    if (person && epoch === this.modelEpoch) this.showPerson(person, latest);
  }

  private showPerson(person: PersonBody, latest: boolean): void {
    if (!this.active) return;
    this.lastPerson = person;
    this.host.show(person, latest);
    this.updateExtras(person);
  }

  private updateExtras(person: PersonBody): void {
    this.fitView.showPerson(person, this.display, this.faces);
  }

  private setDisplay(display: Display): void {
    this.display = display;
    this.refresh();
  }

  /** Re-derives the person from the last decode (display or post-processing changed). */
  private refresh(): void {
    if (!this.active) return;
    if (this.personDecoded) void this.requestPerson(true);
    else if (this.lastPerson) this.updateExtras(this.lastPerson);
  }

  private leaveScanMode(): void {
    this.endScanMode(() => t('scan.ended'), true);
  }

  /** Back to model bodies; `release` asks the host to show the current code's own body (not
   * when the host is about to load another model anyway). */
  private endScanMode(status: () => string, release: boolean): void {
    this.fittedCode = null;
    this.fitSex = null;
    this.lastPerson = null;
    this.personDecoded = false;
    this.fitView.hide();
    this.rawView.hide();
    this.rawFitted = false;
    this.leave.hidden = true;
    this.setStatus(status);
    if (release) this.host.release();
  }
}

/** Mounts the panel at the end of `container` with the hub as its host: a fitted code goes
 * through the same check as any code from inside the app, and its persons are the body shown. */
export function mountScanPanel(hub: AppHub, container: HTMLElement): ScanPanel {
  const panel = new ScanPanel({ modelsUrl: hub.modelsUrl, scanSession: () => hub.model.scanSession(), sex: () => hub.store.state.sex, code: () => hub.store.state.code,
    latents: () => hub.latents(), sampler: () => hub.loadedModel?.sampler ?? null,
    setCode: (code) => hub.setCheckedCode(code, () => t('notes.whatFit')), release: () => hub.model.decode(hub.store.state.code),
    show: (person, latest) => hub.shown.showPerson(person, latest) });
  panel.mount(container);
  hub.scan = panel;
  hub.signals.modelChanging.add(() => panel.modelChanging());
  return panel;
}
