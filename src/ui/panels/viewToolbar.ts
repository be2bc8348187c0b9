/** The view toolbar: camera directions, skin opacity, and the layers (bones, wrap, the
 * collision step, with what that step did to the body shown). View choices are no body state:
 * they take no undo step and are not in the link. */
import type { ViewDirection } from '../../view/bodyView';
import type { AppHub } from '../hub';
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
  hub.signals.collisionStep.add((step) => {
    status.textContent = describeCollisionStep(step, resolve.checked);
  });
}

function mountOpacity(hub: AppHub, root: HTMLElement): void {
  const opacity = part<HTMLInputElement>(root, '#opacity');
  const value = part(root, '#opacity-value');
  const setOpacity = (to: number): void => {
    opacity.value = String(to);
    value.textContent = to.toFixed(2);
    hub.view.setSkinOpacity(to);
  };
  opacity.addEventListener('input', () => setOpacity(Number(opacity.value)));
  root.querySelectorAll<HTMLButtonElement>('[data-opacity]').forEach((button) =>
    button.addEventListener('click', () => setOpacity(Number(button.dataset.opacity))));
  setOpacity(Number(opacity.value));
}

/** Beside the switch: nothing when it is off (or a scan's person is shown). */
function describeCollisionStep({ settled, modelView, failure }: CollisionStatus, switchedOn: boolean): string {
  if (!modelView || !switchedOn) return '';
  if (failure) return `collision step failed for this body (${failure}); the decoded skin is shown`;
  if (settled) return `skin moved at ${settled.skinVerticesMoved.toLocaleString('en')} vertices, by up to ${settled.skinMaxMoveMm.toFixed(0)} mm`;
  return 'skin clear of the skeleton';
}
