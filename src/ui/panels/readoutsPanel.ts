/** "Measured on the mesh": the readouts of the body shown, and the density its mass uses (a
 * density is body state: an undo step, in the link; one outside human bodies is refused). */
import type { AppHub } from '../hub';
import { onLanguageChange, t } from '../i18n';
import { renderReadouts } from '../readouts';
import { DENSITY_RANGE_KG_PER_M3 } from '../stateValidation';
import { part } from './dom';

export function mountReadouts(hub: AppHub, root: HTMLElement): void {
  const list = part(root, '#readouts');
  hub.signals.readoutsShown.add((readouts) => renderReadouts(list, readouts));
  onLanguageChange(() => {
    if (hub.shown.readouts) renderReadouts(list, hub.shown.readouts);
  });

  const density = part<HTMLInputElement>(root, '#density');
  hub.store.subscribe((state) => {
    density.value = String(state.densityKgPerM3);
  });
  density.addEventListener('change', () => {
    const value = Number(density.value);
    const { low, high } = DENSITY_RANGE_KG_PER_M3;
    if (density.value !== '' && Number.isFinite(value) && value >= low && value <= high) hub.store.setDensity(value);
    else {
      const typed = density.value;
      hub.notice(() => [typed === '' ? t('body.densityEmpty', { low, high }) : t('body.densityRefused', { value: typed, low, high })]);
      density.value = String(hub.store.state.densityKgPerM3);
    }
  });
}
