/** What the scan panel shows of a raw scan: how it was placed, in words, with one-click
 * corrections (flip up, turn the facing round, mirror, the file's units); then the
 * registration's distances (median, 90th percentile, coverage) and the scan's points coloured
 * by their distance to the registered model, with the legend in mm; and the choice of showing
 * the person in the scan's pose. The panel runs the corrections; this view only asks for them. */
import type { PlacementSummary } from '../../scan/rawImport';
import type { LengthUnitGuess, PlacementCorrections } from '../../scan/raw/placement';
import { heatmapColors, legendMaxMm, rampCss } from '../heatmap';
import { formatFixed, formatNumber, onLanguageChange, t } from '../i18n';
import { element, translated, translatedAttribute } from './dom';
import { flagWords, keptWords, placementLines, UNIT_WORDS } from './placementWords';
import { RawScanCloud } from './rawScanCloud';

export interface RawScanViewHost {
  /** Place the raw scan again with these corrections and register it again. */
  correct(corrections: PlacementCorrections): void;
  /** Show the person in the scan's pose (true) or the rest pose. */
  showPosed(posed: boolean): void;
}

export interface RegistrationShown {
  points: Float32Array;
  scanToModelMm: Float32Array;
  medianMm: number;
  p90Mm: number;
  coverage: number;
}

/** The legend's top: a round number of mm above nearly all points (98 %), so that a few stray
 * points far from the body do not wash out the colours of the rest. */
export function cloudLegendMaxMm(distancesMm: Float32Array): number {
  if (distancesMm.length === 0) return 1;
  const sorted = Float32Array.from(distancesMm).sort();
  const high = sorted[Math.min(sorted.length - 1, Math.floor(0.98 * sorted.length))];
  return legendMaxMm(Float32Array.of(Number.isFinite(high) ? high : 0));
}

const UNITS: readonly LengthUnitGuess[] = ['m', 'cm', 'mm', 'in'];

export class RawScanView {
  private readonly placement = element('section', { className: 'raw-placement', hidden: true });
  private readonly unsure = translated('p', 'scan.rawPlacementUnsure', { className: 'raw-unsure', hidden: true });
  private readonly lines = element('ul', { className: 'raw-lines' });
  private readonly kept = element('p', { className: 'note raw-kept' });
  private readonly flipUp = translated('button', 'scan.rawFlipUp', { type: 'button' });
  private readonly turnFacing = translated('button', 'scan.rawTurnFacing', { type: 'button' });
  private readonly mirror = translated('button', 'scan.rawMirror', { type: 'button' });
  private readonly units = translatedAttribute(element('select', { className: 'raw-units' }), 'aria-label', 'scan.rawSetUnits');
  private readonly result = element('p', { className: 'raw-result', hidden: true });
  private readonly legend = element('div', { className: 'raw-legend', hidden: true });
  private readonly cloudBox = translatedAttribute(element('div', { className: 'raw-cloud', hidden: true, role: 'img' }),
    'aria-label', 'scan.rawCloudView');
  private readonly posedInput = element('input', { type: 'checkbox', className: 'raw-posed' });
  private readonly posedLabel = element('label', { className: 'raw-posed-label', hidden: true }, this.posedInput, ' ',
    translated('span', 'scan.rawShowPosed'));
  private cloud: RawScanCloud | null = null;
  private summary: PlacementSummary | null = null;
  private shown: RegistrationShown | null = null;

  constructor(private readonly host: RawScanViewHost) {
    const corrections = element('div', { className: 'raw-corrections', role: 'group' },
      this.flipUp, this.turnFacing, this.mirror,
      element('label', {}, translated('span', 'scan.rawSetUnits'), ' ', this.units));
    translatedAttribute(corrections, 'aria-label', 'scan.rawCorrections');
    this.placement.append(translated('h3', 'scan.rawPlacementHeading'), this.unsure, this.lines, this.kept, corrections);
    this.writeUnits();
    const correct = (change: (c: PlacementCorrections) => PlacementCorrections): void => {
      if (this.summary) this.host.correct(change({ ...this.summary.corrections }));
    };
    this.flipUp.addEventListener('click', () => correct((c) => ({ ...c, flipUp: !c.flipUp })));
    this.turnFacing.addEventListener('click', () => correct((c) => ({ ...c, flipFacing: !c.flipFacing })));
    // The mirror may have been decided from the triangles' winding: the click turns the choice shown.
    this.mirror.addEventListener('click', () => correct((c) => ({ ...c, mirrored: !(c.mirrored ?? this.summary?.mirrored ?? false) })));
    this.units.addEventListener('change', () => {
      const value = this.units.value;
      const unit = UNITS.find((u) => u === value);
      correct((c) => ({ ...c, unit }));
    });
    this.posedInput.addEventListener('change', () => this.host.showPosed(this.posedInput.checked));
    onLanguageChange(() => {
      this.writeUnits();
      if (this.summary) this.writePlacement(this.summary);
      if (this.shown) this.writeRegistration(this.shown);
    });
  }

  get elements(): HTMLElement[] {
    return [this.placement, this.result, this.legend, this.cloudBox, this.posedLabel];
  }

  /** Whether the person is to be shown in the scan's pose. */
  get posed(): boolean {
    return this.posedInput.checked && !this.posedLabel.hidden;
  }

  private writeUnits(): void {
    const chosen = this.units.value;
    this.units.replaceChildren(element('option', { value: '', textContent: t('scan.rawUnitsAuto') }),
      ...UNITS.map((u) => element('option', { value: u, textContent: t(UNIT_WORDS[u]) })));
    this.units.value = chosen;
  }

  /** A placement's words; what was shown of an earlier registration goes. */
  showPlacement(summary: PlacementSummary): void {
    this.summary = summary;
    this.writePlacement(summary);
    this.placement.hidden = false;
    this.units.value = summary.corrections.unit ?? '';
    this.hideRegistration();
  }

  private writePlacement(summary: PlacementSummary): void {
    this.placement.dataset.confident = String(summary.confident);
    this.unsure.hidden = summary.confident;
    this.lines.replaceChildren(...placementLines(summary).map((line) => {
      const item = element('li', { textContent: line.text });
      item.dataset.question = line.question;
      if (line.flag) {
        item.dataset.flag = line.flag;
        item.append(' ', element('strong', { textContent: `(${flagWords(line.flag)})` }));
      }
      return item;
    }));
    this.kept.textContent = keptWords(summary);
  }

  /** Corrections are offered only while nothing runs. */
  setEnabled(enabled: boolean): void {
    for (const control of [this.flipUp, this.turnFacing, this.mirror, this.units]) control.disabled = !enabled;
  }

  showRegistration(shown: RegistrationShown): void {
    this.shown = shown;
    this.writeRegistration(shown);
    this.result.hidden = false;
    this.legend.hidden = false;
    this.cloudBox.hidden = false;
    this.posedLabel.hidden = false;
    this.cloud ??= new RawScanCloud(this.cloudBox);
    this.cloud.show(shown.points, heatmapColors(shown.scanToModelMm, cloudLegendMaxMm(shown.scanToModelMm)));
  }

  private writeRegistration(shown: RegistrationShown): void {
    this.result.textContent = t('scan.rawScanToModel', { median: formatFixed(shown.medianMm, 1), p90: formatFixed(shown.p90Mm, 1),
      coverage: formatFixed(100 * shown.coverage, 0) });
    this.result.dataset.medianMm = shown.medianMm.toFixed(3);
    this.result.dataset.p90Mm = shown.p90Mm.toFixed(3);
    this.result.dataset.coverage = shown.coverage.toFixed(4);
    const max = cloudLegendMaxMm(shown.scanToModelMm);
    const bar = element('div', { className: 'scan-legend-bar' });
    bar.style.background = rampCss();
    this.legend.replaceChildren(
      element('span', { textContent: t('scan.rawHeatmapLegend', { max: t('scan.millimetres', { value: formatNumber(max, 2) }) }) }),
      bar,
      element('div', { className: 'scan-legend-labels' },
        ...[0, max / 2, max].map((mm) => element('span', { textContent: t('scan.millimetres', { value: formatNumber(mm, 2) }) }))));
  }

  private hideRegistration(): void {
    this.shown = null;
    this.result.hidden = true;
    this.legend.hidden = true;
    this.cloudBox.hidden = true;
    this.posedLabel.hidden = true;
  }

  /** Scan mode ended, or a registered scan shown instead: nothing of a raw scan is shown. */
  hide(): void {
    this.summary = null;
    this.placement.hidden = true;
    this.hideRegistration();
    this.posedInput.checked = false;
  }
}
