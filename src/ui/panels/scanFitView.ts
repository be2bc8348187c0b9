/** What the scan panel shows of a fit and of the person edited from it: the skin error and
 * the fit's quality in words, the choice of what to show, the displacement legend, and the
 * comparison view (the scan overlaid, or the displacement heatmap). */
import type { FitSummary, PersonBody } from '../../fit/scanSessionProtocol';
import type { FitQuality } from '../fitQuality';
import { heatmapColors, legendMaxMm, rampCss } from '../heatmap';
import { element } from './dom';
import { ScanCompareView } from './scanCompareView';

export type Display = 'edited' | 'scan' | 'overlay' | 'heatmap';

const DISPLAYS: readonly (readonly [Display, string])[] = [
  ['edited', 'Edited person'], ['scan', 'Original scan'], ['overlay', 'Overlay'], ['heatmap', 'Displacement heatmap'],
];

const STOP_REASONS: Record<FitSummary['stopReason'], string> = { converged: 'converged', diverged: 'stopped: loss rose',
  'max-steps': 'step limit', cancelled: 'cancelled, best so far kept' };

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
  private readonly compareBox = element('div', { className: 'scan-compare', hidden: true, ariaLabel: 'Scan comparison view' });
  private compareView: ScanCompareView | null = null;

  constructor(private readonly host: ComparisonHost, onDisplay: (display: Display) => void) {
    for (const [value, label] of DISPLAYS) {
      const input = element('input', { type: 'radio', name: 'scan-display', value, checked: value === 'edited' });
      input.addEventListener('change', () => onDisplay(value));
      this.displayGroup.append(element('label', {}, input, ` ${label}`));
    }
    this.displayGroup.prepend(element('legend', { textContent: 'Show' }));
  }

  /** The view's elements, in page order. */
  get elements(): HTMLElement[] {
    return [this.result, this.quality, this.displayGroup, this.compareBox, this.legend];
  }

  /** A fit's figures and its quality in words; the display choice appears with them. */
  showFit(fit: FitSummary, words: FitQuality): void {
    this.result.hidden = false;
    this.result.textContent = `Skin error (mean absolute, Eq. 10): ${fit.maeMm.toFixed(2)} mm ` +
      `(start ${fit.startMaeMm.toFixed(2)} mm${Number.isFinite(fit.encoderMaeMm) ? `, encoder ${fit.encoderMaeMm.toFixed(2)} mm` : ''}) · ${fit.steps} steps, ${STOP_REASONS[fit.stopReason]} · ${(fit.fitMs / 1000).toFixed(1)} s`;
    this.result.dataset.maeMm = fit.maeMm.toFixed(3);
    this.quality.textContent = words.text;
    this.quality.dataset.level = words.level;
    this.quality.hidden = false;
    this.displayGroup.hidden = false;
  }

  /** The legend and comparison of a person shown (`faces`: the model's, for the comparison view). */
  showPerson(person: PersonBody, display: Display, faces: Uint32Array | null): void {
    const heat = display === 'heatmap';
    const max = legendMaxMm(person.displacementMm);
    const colors = heat ? heatmapColors(person.displacementMm, max) : null;
    this.showComparison(person, display, colors, faces);
    let sum = 0;
    for (let i = 0; i < person.displacementMm.length; i++) sum += person.displacementMm[i];
    const mean = sum / person.displacementMm.length;
    this.legend.hidden = false;
    this.legend.replaceChildren(
      element('span', { textContent: `Displacement from the scan: mean ${mean.toFixed(1)} mm` }),
      ...(heat ? [element('div', { className: 'scan-legend-bar' }), element('div', { className: 'scan-legend-labels' },
        element('span', { textContent: '0 mm' }), element('span', { textContent: `${max / 2} mm` }), element('span', { textContent: `${max} mm` }))] : []),
      element('span', { className: 'note', textContent: person.wrapCollisions
        ? `Collisions: ${person.wrapCollisions.tooClose} wrap vertices within 2.5 mm of the skin, ${person.wrapCollisions.outside} left outside · post-processing ${person.postprocessMs.toFixed(0)} ms`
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
