/** The view toolbar: camera directions, skin opacity, and the layers (bones, wrap, the
 * collision step, with what that step did to the body shown). View choices are no body state:
 * they take no undo step and are not in the link. */
import type { ViewDirection } from '../../view/bodyView';
import type { AppHub } from '../hub';
import { formatCount, formatFixed, formatNumber, onLanguageChange, t } from '../i18n';
import type { CollisionStatus } from '../signals';
import { part } from './dom';

export function mountViewToolbar(hub: AppHub, root: HTMLElement): void {
  root.querySelectorAll<HTMLButtonElement>('[data-view]').forEach((button) =>
    button.addEventListener('click', () => hub.view.view(button.dataset.view as ViewDirection)));
  mountOpacity(hub, root);

  const bones = part<HTMLInputElement>(root, '#show-bones');
  const wrap = part<HTMLInputElement>(root, '#show-wrap');
  const resolve = part<HTMLInputElement>(root, '#resolve-collisions');
  const status = part(root, '#collision-status');
  const layers = (): void => {
    hub.viewOptions.wrapShown = wrap.checked;
    hub.view.setLayerVisibility({ bones: bones.checked, wrap: wrap.checked });
  };
  bones.addEventListener('change', layers);
  wrap.addEventListener('change', layers);
  // The decoded body again, with or without the collision step.
  resolve.addEventListener('change', () => {
    hub.viewOptions.resolveCollisions = resolve.checked;
    hub.redecode();
  });
  hub.viewOptions.resolveCollisions = resolve.checked;
  layers();
  let last: CollisionStatus | null = null;
  hub.signals.collisionStep.add((step) => {
    last = step;
    status.textContent = describeCollisionStep(step, resolve.checked);
  });
  onLanguageChange(() => {
    if (last) status.textContent = describeCollisionStep(last, resolve.checked);
  });
}

function mountOpacity(hub: AppHub, root: HTMLElement): void {
  const opacity = part<HTMLInputElement>(root, '#opacity');
  const value = part(root, '#opacity-value');
  const setOpacity = (to: number): void => {
    opacity.value = String(to);
    value.textContent = formatFixed(to, 2);
    opacity.setAttribute('aria-valuetext', t('page.opacityValueText', { value: formatFixed(to, 2) }));
    hub.view.setSkinOpacity(to);
  };
  onLanguageChange(() => setOpacity(Number(opacity.value)));
  opacity.addEventListener('input', () => setOpacity(Number(opacity.value)));
  root.querySelectorAll<HTMLButtonElement>('[data-opacity]').forEach((button) =>
    button.addEventListener('click', () => setOpacity(Number(button.dataset.opacity))));
  setOpacity(Number(opacity.value));
}

/** Beside the switch: nothing when it is off (or a scan's person is shown). */
function describeCollisionStep({ settled, modelView, failure }: CollisionStatus, switchedOn: boolean): string {
  if (!modelView || !switchedOn) return '';
  if (failure) return t('page.collisionFailed', { failure });
  if (settled) return t('page.collisionMoved', { count: formatCount(settled.skinVerticesMoved), mm: formatNumber(settled.skinMaxMoveMm, 0) });
  return t('page.collisionClear');
}
