/** The "Fit a scan" panel: pick or drop a registered scan (or try an example), fit the model
 * to it in a worker with progress and cancel, then edit the person: every later decode of the
 * app is turned into the delta-edited scan (Eq. 11) with the post-processing of Section 5.
 * The panel owns no body state: it sets the fitted code through the host (the app's store)
 * and hands bodies to the host to show. A refused file leaves the current body untouched. */
import type { LatentInfo, Sex } from '../../model/bundleTypes';
import type { DecodedBody } from '../../model/protocol';
import { ScanClient } from '../../scan/scanClient';
import { ScanError } from '../../scan/scanError';
import { describeUnits, type ImportedScan } from '../../scan/importScan';
import { parseExampleList, type ExampleScan } from '../../scan/examples';
import type { ScanSessionClient } from '../../fit/scanSessionClient';
import { ScanAuditClient } from '../../fit/scanAuditClient';
import type { FitSummary, PersonAsk, PersonBody } from '../../fit/scanSessionProtocol';
import { ALL_STEPS, type FixedLayer, type PostprocessSteps } from '../../postprocess/postprocessLayers';
import { sampleCode, seededUniform, type CodeSampler } from '../../model/latentSpace';
import { describeFitQuality } from '../fitQuality';
import type { ScanFitReport, ScanTestHook } from '../testHook';
import type { AppHub } from '../hub';
import { element } from './dom';
import { ScanFitView, type ComparisonHost, type Display } from './scanFitView';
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
  symmetrize: 'Symmetrize face', smooth: 'Smooth skin (one step)', stitchHead: 'Keep the scan\'s head', pushOut: 'Resolve collisions',
};

/** A fit whose model was switched while it ran. */
class StaleFit extends Error {
  constructor(name: string, sex: Sex, now: Sex) {
    super(`The fit of ${name} was stopped and dropped: the model was switched from ${sex} to ${now} while it ran. ` +
      `Fit the scan again with the ${now} model if that is the scan's.`);
  }
}

export class ScanPanel {
  private readonly root = element('section', { className: 'scan-panel' });
  private readonly status = element('p', { className: 'scan-status', role: 'status' });
  private readonly errorLine = element('p', { className: 'scan-error', role: 'alert', hidden: true });
  private readonly progress = element('progress', { max: 100, value: 0, hidden: true });
  private readonly cancel = element('button', { type: 'button', textContent: 'Cancel', hidden: true });
  private readonly fitView: ScanFitView;
  private faces: Uint32Array | null = null;
  private readonly leave = element('button', { type: 'button', textContent: 'Leave scan mode', hidden: true });
  private readonly examplesSelect = element('select', { ariaLabel: 'Example scan' });
  private readonly exampleButton = element('button', { type: 'button', textContent: 'Try an example', disabled: true });
  private readonly fileInput = element('input', { type: 'file', accept: '.obj,.ply,model/obj,application/octet-stream' });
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

  constructor(private readonly host: ScanPanelHost) {
    this.fitView = new ScanFitView(host, (display) => this.setDisplay(display));
    this.build();
    void this.loadExamples();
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
    if (this.fittedCode) this.endScanMode('Scan mode ended: the model was switched; fit the scan again with this model.', false);
  }

  /** Called with every decoded body; returns true when the panel shows the person instead. */
  interceptDecoded(_body: DecodedBody, latest: boolean): boolean {
    if (!this.active) return false;
    this.personDecoded = true;
    void this.requestPerson(latest);
    return true;
  }

  private build(): void {
    const drop = element('div', { className: 'scan-drop', tabIndex: 0, ariaLabel: 'Drop a scan file here' },
      element('span', { textContent: 'Drop a registered scan (OBJ or PLY, 13,348 vertices) here, or ' }),
      element('label', { className: 'file-button' }, 'choose a file', this.fileInput));
    drop.addEventListener('dragover', (event) => {
      event.preventDefault();
      drop.classList.add('over');
    });
    drop.addEventListener('dragleave', () => drop.classList.remove('over'));
    drop.addEventListener('drop', (event) => {
      event.preventDefault();
      drop.classList.remove('over');
      const file = event.dataTransfer?.files?.[0];
      if (file) void this.loadFile(file.name, () => file.arrayBuffer());
    });
    this.fileInput.addEventListener('change', () => {
      const file = this.fileInput.files?.[0];
      this.fileInput.value = '';
      if (file) void this.loadFile(file.name, () => file.arrayBuffer());
    });
    this.exampleButton.addEventListener('click', () => {
      const example = this.examples[Number(this.examplesSelect.value)];
      if (example) void this.loadExample(example);
    });
    this.cancel.addEventListener('click', () => this.session?.cancelFit());
    this.leave.addEventListener('click', () => this.leaveScanMode());

    const stepsGroup = element('fieldset', { className: 'scan-steps' }, element('legend', { textContent: 'Post-processing' }));
    for (const key of Object.keys(STEP_LABELS) as (keyof PostprocessSteps)[]) {
      const input = element('input', { type: 'checkbox', checked: this.steps[key], id: `scan-step-${key}` });
      input.addEventListener('change', () => {
        this.steps = { ...this.steps, [key]: input.checked };
        this.refresh();
      });
      stepsGroup.append(element('label', {}, input, ` ${STEP_LABELS[key]}`));
    }
    this.root.append(
      element('h2', { textContent: 'Fit a scan' }),
      element('p', { className: 'note', textContent: 'The scan is read, fitted and edited on this device; nothing is uploaded.' }),
      drop,
      element('div', { className: 'scan-examples' }, this.examplesSelect, this.exampleButton),
      this.status, this.errorLine,
      element('div', { className: 'scan-progress' }, this.progress, this.cancel),
      ...this.fitView.elements, stepsGroup, this.leave);
  }

  private async loadExamples(): Promise<void> {
    try {
      const response = await fetch(`${this.host.modelsUrl}../examples/examples.json`, { cache: 'no-cache' });
      if (!response.ok) throw new Error(String(response.status));
      this.examples = parseExampleList(await response.json());
    } catch {
      this.examples = [];
    }
    this.examplesSelect.replaceChildren(...this.examples.map((e, i) =>
      element('option', { value: String(i), textContent: `${e.label}${e.sex ? ` (${e.sex}${e.units ? `, ${e.units}` : ''})` : ''}` })));
    this.exampleButton.disabled = this.examples.length === 0;
    if (this.examples.length === 0) this.examplesSelect.append(element('option', { textContent: 'no examples available' }));
  }

  private async loadExample(example: ExampleScan): Promise<void> {
    if (example.sex && example.sex !== this.host.sex()) {
      this.showError(`${example.label} is a ${example.sex} scan: switch to the ${example.sex} model first`);
      return;
    }
    await this.loadFile(example.file, async () => {
      const response = await fetch(`${this.host.modelsUrl}../examples/${example.file}`, { cache: 'no-cache' });
      if (!response.ok) throw new ScanError('empty', `example ${example.file} is missing (HTTP ${response.status})`);
      return response.arrayBuffer();
    });
  }

  private showError(message: string): void {
    this.errorLine.textContent = message;
    this.errorLine.hidden = false;
  }

  private setBusy(busy: boolean, name = ''): void {
    this.busy = busy;
    this.busyName = name;
    this.exampleButton.disabled = busy || this.examples.length === 0;
    this.fileInput.disabled = busy;
    this.progress.hidden = !busy;
    this.cancel.hidden = !busy;
  }

  /** Read → parse (worker) → fit (worker) → show. Any refusal leaves the body as it was. */
  private async loadFile(name: string, read: () => Promise<ArrayBuffer>): Promise<void> {
    if (this.busy) {
      this.showError(`${name} was not read: ${this.busyName} is being fitted. Wait for it or cancel it, then choose the file again.`);
      return;
    }
    this.errorLine.hidden = true;
    this.setBusy(true, name);
    this.progress.removeAttribute('value');
    const sex = this.host.sex();
    const epoch = this.modelEpoch;
    const stillCurrent = (): void => {
      if (epoch !== this.modelEpoch) throw new StaleFit(name, sex, this.host.sex());
    };
    try {
      this.status.textContent = `Reading ${name}…`;
      if (!this.session) {
        this.session = this.host.scanSession();
        this.session.editDecodes({ ask: (code) => this.personAsk(code), shown: (person, latest) => {
          this.personDecoded = true;
          this.showPerson(person, latest);
        } });
      }
      this.scanClient ??= new ScanClient();
      const [bytes, ready] = await Promise.all([read(), this.session.load(sex)]);
      stillCurrent();
      this.faces = ready.faces;
      const loadedAt = performance.now();
      const { scan } = await this.scanClient.import(name, bytes, ready.meanSkin, ready.faces);
      const importMs = performance.now() - loadedAt;
      stillCurrent();
      this.status.textContent = `${name}: ${describeUnits(scan)}. Fitting…`;
      const fit = await this.fit(scan, sex, stillCurrent);
      this.lastFitReport = { file: name, importMs, fit, toPersonMs: performance.now() - loadedAt };
    } catch (error) {
      if (error instanceof StaleFit) {
        this.showError(error.message);
        this.status.textContent = '';
        return;
      }
      this.showError(error instanceof ScanError ? `Cannot use ${name}: ${error.message}`
        : `Cannot fit ${name}: ${error instanceof Error ? error.message : String(error)}`);
      this.status.textContent = this.active ? 'Still showing the previous scan.' : '';
    } finally {
      this.setBusy(false);
    }
  }

  private async fit(scan: ImportedScan, sex: Sex, stillCurrent: () => void): Promise<FitSummary> {
    const session = this.session!;
    this.progress.value = 0;
    const { fit, person } = await session.fit(scan.skin, this.steps, (step, maxSteps, lossMm) => {
      this.progress.max = maxSteps;
      this.progress.value = step;
      this.status.textContent = `${scan.name}: ${describeUnits(scan)}. Fitting… step ${step}, skin error ${lossMm.toFixed(2)} mm`;
    });
    // A fit that ended after a model switch is of the other model's code: dropped, not drawn.
    stillCurrent();
    this.fittedCode = fit.code;
    this.fitSex = sex;
    this.personDecoded = false;
    this.lastPerson = person;
    this.status.textContent = [`${scan.name}: ${describeUnits(scan)}.`, ...scan.notes].join(' ');
    this.fitView.showFit(fit, describeFitQuality({ maeMm: fit.maeMm, code: fit.code, latents: this.host.latents(), sex, heightM: scan.heightM }));
    this.leave.hidden = false;
    this.host.show(person, true);
    this.updateExtras(person);
    this.host.setCode(Array.from(fit.code));
    return fit;
  }

  /** The test hook's view of the panel (window.__tailorme.scan): example fits through the same
   * path as the button, and the worker's audit of post-processing. */
  testHook(): ScanTestHook {
    return {
      fitExample: async (file) => {
        const example = this.examples.find((e) => e.file === file);
        if (!example) throw new Error(`no example ${file} (examples.json lists ${this.examples.map((e) => e.file).join(', ')})`);
        this.lastFitReport = null;
        await this.loadExample(example);
        const report = this.lastFitReport as ScanFitReport | null; // set by loadExample's flow
        if (!report || report.file !== file) throw new Error(this.errorLine.textContent || `${file} was not fitted`);
        return report;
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
    return { steps: this.steps, fixedLayer: this.fixedLayer(code), show: this.display === 'scan' ? 'scan' : 'edited' };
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
    this.endScanMode('Scan mode ended; the model body is shown.', true);
  }

  /** Back to model bodies; `release` asks the host to show the current code's own body (not
   * when the host is about to load another model anyway). */
  private endScanMode(status: string, release: boolean): void {
    this.fittedCode = null;
    this.fitSex = null;
    this.lastPerson = null;
    this.personDecoded = false;
    this.fitView.hide();
    this.leave.hidden = true;
    this.status.textContent = status;
    if (release) this.host.release();
  }
}

/** Mounts the panel at the end of `container` with the hub as its host: a fitted code goes
 * through the same check as any code from inside the app, and its persons are the body shown. */
export function mountScanPanel(hub: AppHub, container: HTMLElement): ScanPanel {
  const panel = new ScanPanel({ modelsUrl: hub.modelsUrl, scanSession: () => hub.model.scanSession(), sex: () => hub.store.state.sex, code: () => hub.store.state.code,
    latents: () => hub.latents(), sampler: () => hub.loadedModel?.sampler ?? null,
    setCode: (code) => hub.setCheckedCode(code, 'The fitted body'), release: () => hub.model.decode(hub.store.state.code),
    show: (person, latest) => hub.shown.showPerson(person, latest) });
  panel.mount(container);
  hub.scan = panel;
  hub.signals.modelChanging.add(() => panel.modelChanging());
  return panel;
}
