/** "Random body": a code drawn around the current one (all latents, or the skeleton's or the
 * soft tissue's alone), with the codes' correlation when the bundle has it, checked like any
 * code from inside the app. */
import { sampleCode, seededUniform, type LatentGroup } from '../../model/latentSpace';
import type { AppHub } from '../hub';
import { t } from '../i18n';
import { part } from './dom';

export function mountRandomBody(hub: AppHub, root: HTMLElement): void {
  const spread = part<HTMLSelectElement>(root, '#random-spread');
  const group = part<HTMLSelectElement>(root, '#random-group');
  part(root, '#random').addEventListener('click', () => {
    const sigmas = Number(spread.value);
    const latents = group.value as LatentGroup;
    const seed = crypto.getRandomValues(new Uint32Array(1))[0];
    hub.setCheckedCode(sampleCode(hub.latents(), hub.store.state.code, sigmas, latents, seededUniform(seed),
      hub.loadedModel?.sampler ?? null), () => t('notes.whatRandom'));
  });
}
