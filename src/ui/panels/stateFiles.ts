/** Save and load the body state as a small JSON file. A file that is refused says why and
 * leaves the body shown; one that is read goes through the same check as a link. */
import { downloadFile } from '../../io/download';
import type { AppHub } from '../hub';
import { t } from '../i18n';
import { candidateFromStateFile, parseStateFile, toStateFile } from '../stateFile';
import { checkBodyState } from '../stateValidation';
import { part } from './dom';

export function mountStateFiles(hub: AppHub, root: HTMLElement): void {
  part(root, '#save-state').addEventListener('click', () => {
    const { state } = hub.store;
    const file = toStateFile(state, hub.latents(), hub.shown.readouts?.measurementsCm);
    downloadFile(`tailorme-${state.sex}-state.json`, JSON.stringify(file, null, 1), 'application/json');
  });
  part<HTMLInputElement>(root, '#load-state').addEventListener('change', (event) => {
    const input = event.target as HTMLInputElement;
    const file = input.files?.[0];
    if (file) void file.text().then((text) => loadState(hub, text));
    input.value = '';
  });
}

function loadState(hub: AppHub, text: string): void {
  try {
    const file = parseStateFile(text);
    const info = hub.infos[file.sex];
    if (!info) throw new Error(t(file.sex === 'female' ? 'notes.femaleUnavailable' : 'notes.maleUnavailable'));
    const { candidate, notes } = candidateFromStateFile(file, info.latents);
    hub.applyOutsideState(file.sex, (latents) => checkBodyState(candidate, latents, 'The state file',
      hub.store.state.densityKgPerM3), notes);
  } catch (error) {
    hub.notice([t('notes.fileRefused', { problem: error instanceof Error ? error.message : String(error) })]);
  }
}
