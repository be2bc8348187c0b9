/** The header's model switch (female / male): a change asks the hub for the other model; the
 * radio follows the model that loaded (a link or a file may switch it too). */
import type { Sex } from '../../model/bundleTypes';
import type { AppHub } from '../hub';
import { part } from './dom';

export function mountModelSwitch(hub: AppHub, root: HTMLElement): void {
  root.querySelectorAll<HTMLInputElement>('input[name=sex]').forEach((input) => {
    input.id = `sex-${input.value}`;
    input.addEventListener('change', () => hub.switchModel(input.value as Sex));
  });
  hub.signals.modelLoaded.add((model) => {
    part<HTMLInputElement>(root, `#sex-${model.sex}`).checked = true;
  });
}
