/** The body state in the page's address: the link read when a model first loads (checked; the
 * mean body when there is none or it is refused), written shortly after each edit, and followed
 * when it changes while the page is open (edited by hand, back / forward). */
import type { ModelInfo } from '../../model/bundleTypes';
import { DEFAULT_DENSITY_KG_PER_M3, type BodyState } from '../bodyState';
import type { AppHub } from '../hub';
import { t } from '../i18n';
import { checkBodyState, checkDensity, type CheckedState } from '../stateValidation';
import { encodeStateHash, readStateHash } from '../urlState';

/** Waits for a drag to pause before the address is rewritten. */
const WRITE_DELAY_MS = 250;

export function mountLinkSync(hub: AppHub): void {
  hub.startState = (info) => linkedState(hub, info);
  let timer = 0;
  hub.store.subscribe((state) => {
    if (state.code.length === 0) return;
    window.clearTimeout(timer);
    timer = window.setTimeout(() => history.replaceState(null, '', encodeStateHash(state)), WRITE_DELAY_MS);
  });
  window.addEventListener('hashchange', () => followLink(hub));
}

function linkedState(hub: AppHub, info: ModelInfo): BodyState {
  const defaultDensity = info.density_kg_per_m3 ?? DEFAULT_DENSITY_KG_PER_M3;
  const mean: BodyState = { sex: info.sex, code: info.mean_code.slice(), densityKgPerM3: defaultDensity };
  const reading = readStateHash(location.hash);
  if (reading.kind === 'empty') return mean;
  // Each notice is a function: the checks are pure, so a switch of language words them anew.
  const instead = (): string => t(info.sex === 'female' ? 'notes.meanFemaleInstead' : 'notes.meanMaleInstead');
  if (reading.kind === 'broken') {
    const hash = location.hash;
    hub.notice(() => [t('notes.linkUnreadable', { problem: brokenProblem(hash), instead: instead() })]);
    return mean;
  }
  const { candidate } = reading;
  const check = (): CheckedState => checkBodyState(candidate, info.latents, t('notes.whatLink'), defaultDensity);
  const checked = check();
  if (!checked.state) {
    hub.notice(() => check().notes.map((note, i) => (i === 0 ? t('notes.noteInstead', { note, instead: instead() }) : note)));
    return { ...mean, densityKgPerM3: checkDensity(candidate.densityKgPerM3, defaultDensity, t('notes.whatLink')).densityKgPerM3 };
  }
  hub.notice(() => check().notes);
  return checked.state;
}

function followLink(hub: AppHub): void {
  const reading = readStateHash(location.hash);
  if (reading.kind === 'empty') return;
  if (reading.kind === 'broken') {
    const hash = location.hash;
    hub.notice(() => [t('notes.linkUnreadableUnchanged', { problem: brokenProblem(hash) })]);
    return;
  }
  hub.applyOutsideState(reading.candidate.sex, (latents) => checkBodyState(reading.candidate, latents, t('notes.whatLink'),
    hub.store.state.densityKgPerM3), []);
}

/** Why a hash cannot be read, worded in the language of the moment. */
function brokenProblem(hash: string): string {
  const reading = readStateHash(hash);
  return reading.kind === 'broken' ? reading.problem : '';
}
