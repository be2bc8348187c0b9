/** What the scan panel shows of a fit and of the person edited from it: the skin error and
 * the fit's quality in words, the choice of what to show, the displacement legend, and the
 * comparison view (the scan overlaid, or the displacement heatmap). */
import type { FitSummary, PersonBody } from '../../fit/scanSessionProtocol';
import type { FitQuality } from '../fitQuality';
import { heatmapColors, legendMaxMm, rampCss } from '../heatmap';
import { formatCount, formatFixed, formatNumber, onLanguageChange, t } from '../i18n';
import { element, translated, translatedAttribute } from './dom';
import { ScanCompareView } from './scanCompareView';

export type Display = 'edited' | 'scan' | 'overlay' | 'heatmap';

const DISPLAYS: readonly (readonly [Display, string])[] = [
  ['edited', 'scan.displayEdited'], ['scan', 'scan.displayScan'], ['overlay', 'scan.displayOverlay'], ['heatmap', 'scan.displayHeatmap'],
];

/** Why the fit ended, in words a clinician reads without knowing the optimizer. */
const STOP_REASONS: Record<FitSummary['stopReason'], string> = { converged: 'scan.stopConverged', 'step-size': 'scan.stopStepSize',
  'max-steps': 'scan.stopMaxSteps', diverged: 'scan.stopDiverged', cancelled: 'scan.stopCancelled' };

/** The re-placements of the scan onto the fitted body that the fit kept (scanFit.ts). */
function placedAgain(rounds: number): string {
  if (rounds <= 0) return '';
  return rounds === 1 ? t('scan.placedOne') : t('scan.placedMany', { count: formatCount(rounds) });
}

/** How often the fit went back and took a shorter step where the error rose (nothing when never). */
function shortenedSteps(halvings: number): string {
  if (halvings <= 0) return '';
  return halvings === 1 ? t('scan.shortenedOne') : t('scan.shortenedMany', { count: formatCount(halvings) });
}

/** Optional view support of the host: the original scan drawn over the body, and skin colours. */
export interface ComparisonHost {
  showOverlay?(scanSkin: Float32Array | null): void;
  showSkinColors?(colors: Float32Array | null): void;
}

export class ScanFitView {
  private readonly result = element('p', { className: 'scan-result', hidden: true });
  private readonly quality = element('p', { className: 'scan-quality', role: 'status', hidden: true });
  private readonly displayGroup = element('fieldset', { className: 'scan-display', hidden: true });
  private readonly legend = element('div', { className: 'scan-legend', hidden: true });
  private readonly compareBox = translatedAttribute(element('div', { className: 'scan-compare', hidden: true, role: 'group' }), 'aria-label', 'scan.compareView');
  private compareView: ScanCompareView | null = null;
  /** What is shown, kept so that a switch of language rewrites it. */
  private shownFit: { fit: FitSummary; describe: () => FitQuality } | null = null;
  private shownPerson: { person: PersonBody; display: Display } | null = null;

  constructor(private readonly host: ComparisonHost, onDisplay: (display: Display) => void) {
    for (const [value, key] of DISPLAYS) {
      const input = element('input', { type: 'radio', name: 'scan-display', value, checked: value === 'edited' });
      input.addEventListener('change', () => onDisplay(value));
      this.displayGroup.append(element('label', {}, input, ' ', translated('span', key)));
    }
    this.displayGroup.prepend(translated('legend', 'scan.show'));
    onLanguageChange(() => {
      if (this.shownFit && !this.result.hidden) this.writeFit(this.shownFit.fit, this.shownFit.describe());
      if (this.shownPerson && !this.legend.hidden) this.writeLegend(this.shownPerson.person, this.shownPerson.display);
    });
  }

  /** The view's elements, in page order. */
  get elements(): HTMLElement[] {
    return [this.result, this.quality, this.displayGroup, this.compareBox, this.legend];
  }

  /** A fit's figures and its quality in words (`describe` words them in the page's language);
   * the display choice appears with them. */
  showFit(fit: FitSummary, describe: () => FitQuality): void {
    this.shownFit = { fit, describe };
    this.writeFit(fit, describe());
    this.displayGroup.hidden = false;
  }

  private writeFit(fit: FitSummary, words: FitQuality): void {
    this.result.hidden = false;
    this.result.textContent = t('scan.result', { mae: formatFixed(fit.maeMm, 2), start: formatFixed(fit.startMaeMm, 2),
      encoder: Number.isFinite(fit.encoderMaeMm) ? t('scan.resultEncoder', { mm: formatFixed(fit.encoderMaeMm, 2) }) : '',
      steps: formatCount(fit.steps), reason: t(STOP_REASONS[fit.stopReason]), shortened: shortenedSteps(fit.stepHalvings),
      placed: placedAgain(fit.placement.rounds), seconds: formatFixed(fit.fitMs / 1000, 1) });
    this.result.dataset.maeMm = fit.maeMm.toFixed(3);
    this.result.dataset.stopReason = fit.stopReason;
    this.result.dataset.stepHalvings = String(fit.stepHalvings);
    this.quality.textContent = words.text;
    this.quality.dataset.level = words.level;
    this.quality.hidden = false;
  }

  /** The legend and comparison of a person shown (`faces`: the model's, for the comparison view). */
  showPerson(person: PersonBody, display: Display, faces: Uint32Array | null): void {
    const heat = display === 'heatmap';
    const max = legendMaxMm(person.displacementMm);
    const colors = heat ? heatmapColors(person.displacementMm, max) : null;
    this.showComparison(person, display, colors, faces);
    this.shownPerson = { person, display };
    this.writeLegend(person, display);
  }

  private writeLegend(person: PersonBody, display: Display): void {
    const heat = display === 'heatmap';
    const max = legendMaxMm(person.displacementMm);
    let sum = 0;
    for (let i = 0; i < person.displacementMm.length; i++) sum += person.displacementMm[i];
    const mean = sum / person.displacementMm.length;
    this.legend.hidden = false;
    this.legend.replaceChildren(
      element('span', { textContent: t('scan.displacementMean', { mm: formatFixed(mean, 1) }) }),
      ...(heat ? [element('div', { className: 'scan-legend-bar' }), element('div', { className: 'scan-legend-labels' },
        ...[0, max / 2, max].map((mm) => element('span', { textContent: t('scan.millimetres', { value: formatNumber(mm, 2) }) })))] : []),
      element('span', { className: 'note', textContent: person.wrapCollisions
        ? t('scan.collisions', { tooClose: formatCount(person.wrapCollisions.tooClose), outside: formatCount(person.wrapCollisions.outside),
          ms: formatNumber(person.postprocessMs, 0) })
        : '' }));
    const bar = this.legend.querySelector<HTMLElement>('.scan-legend-bar');
    if (bar) bar.style.background = rampCss();
  }

  /** Scan mode ended: nothing of the fit is shown. */
  hide(): void {
    this.displayGroup.hidden = true;
    this.legend.hidden = true;
    this.compareBox.hidden = true;
    this.result.hidden = true;
    this.quality.hidden = true;
    this.host.showOverlay?.(null);
    this.host.showSkinColors?.(null);
  }

  /** Overlay and heatmap: in the main view when the host can draw them, else in the panel's own. */
  private showComparison(person: PersonBody, display: Display, colors: Float32Array | null, faces: Uint32Array | null): void {
    const overlay = display === 'overlay' ? person.scanSkin : null;
    if (this.host.showOverlay && this.host.showSkinColors) {
      this.host.showSkinColors(colors);
      this.host.showOverlay(overlay);
      return;
    }
    const comparing = display === 'overlay' || display === 'heatmap';
    this.compareBox.hidden = !comparing;
    if (!comparing || !faces) return;
    this.compareView ??= new ScanCompareView(this.compareBox);
    this.compareView.setTopology(faces, person.skin.length / 3);
    this.compareView.show(display === 'heatmap' ? 'heatmap' : 'overlay', person.skin, person.skinNormals, person.scanSkin, colors);
  }
}
