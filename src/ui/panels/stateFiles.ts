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
  // Reading the file is pure: done again on a switch of language, it words its notes anew.
  const read = () => {
    const file = parseStateFile(text);
    const info = hub.infos[file.sex];
    if (!info) throw new Error(t(file.sex === 'female' ? 'notes.femaleUnavailable' : 'notes.maleUnavailable'));
    return { file, ...candidateFromStateFile(file, info.latents) };
  };
  try {
    const { file, candidate } = read();
    const density = hub.store.state.densityKgPerM3;
    hub.applyOutsideState(file.sex, (latents) => checkBodyState(candidate, latents, t('notes.whatStateFile'), density),
      () => read().notes);
  } catch {
    hub.notice(() => [t('notes.fileRefused', { problem: refusal(read) })]);
  }
}

/** Why a state file was refused, in the language of the moment. */
function refusal(read: () => unknown): string {
  try {
    read();
    return '';
  } catch (error) {
    return error instanceof Error ? error.message : String(error);
  }
}
