/** The Skeleton and Soft tissue tabs: the latent sliders of the model loaded (built on each
 * load), showing the state as it changes, and the row whose tape is drawn marked. */
import type { AppHub } from '../hub';
import { onLanguageChange } from '../i18n';
import { LatentControls } from '../latentControls';
import { setupTabs } from '../tabs';
import { part } from './dom';

export function mountModelControls(hub: AppHub, root: HTMLElement): void {
  setupTabs(part(root, '[role=tablist]'));
  const controls = new LatentControls({ skeleton: part(root, '#panel-skeleton'), soft: part(root, '#panel-soft') }, hub.store, {
    activeMeasurement: (name) => hub.shown.setActiveTape(name),
  });
  hub.signals.modelLoaded.add((model) => controls.build(model.info.latents, model.editDirections));
  onLanguageChange(() => controls.relabel());
  hub.signals.stateApplied.add((state) => controls.update(state));
  hub.signals.tapeShown.add((name) => root.querySelectorAll<HTMLElement>('.slider-row').forEach((row) =>
    row.classList.toggle('active', row.dataset.latent === name)));
}
