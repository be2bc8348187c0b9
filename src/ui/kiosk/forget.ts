/** Forgetting the person at a kiosk: every part of the page that keeps something of them
 * registers with `onForget` (the study session does); `forgetPerson` runs those, clears the
 * browser's storage for the origin, and loads the page afresh without its hash.
 *
 * Why a fresh load rather than resetting each part in place: everything the page holds in
 * memory goes with it at once — the body store and its undo history, the scan and the fitted
 * person in the model worker, the workers' buffers, every panel's inputs, scroll positions and
 * open dialogs — including parts added later that would otherwise each need a reset of their
 * own, and the state after it is a fresh load's by construction. The service worker serves the
 * page and the model from Cache Storage, so the load costs no network and little time. */
import { wipePersonStorage } from './storageWipe';

type ForgetHook = () => void | Promise<void>;

const hooks: ForgetHook[] = [];
let forgetting: Promise<void> | null = null;

/** Calls `hook` when the person is forgotten (before the storage is cleared and the page loads
 * afresh); returns a function that unregisters it. */
export function onForget(hook: ForgetHook): () => void {
  hooks.push(hook);
  return () => {
    const index = hooks.indexOf(hook);
    if (index >= 0) hooks.splice(index, 1);
  };
}

/** Forgets the person now. A hook that fails does not stop the rest: the storage is cleared
 * and the page loaded afresh all the same. */
export function forgetPerson(): Promise<void> {
  forgetting ??= (async () => {
    for (const hook of hooks.slice()) {
      try {
        await hook();
      } catch {
        // The fresh load below drops what the hook would have cleared from memory.
      }
    }
    try {
      await wipePersonStorage();
    } finally {
      const next = nextPersonAddress(location.pathname, location.search);
      history.replaceState(null, '', next);
      location.replace(next);
    }
  })();
  return forgetting;
}

/** The page's address for the next person: without the hash (the body's code) and without the
 * language the last person chose (`lang`, so the kiosk's own language holds again); the rest
 * of the query (`?kiosk`, `?threads=N`) is kept as written. */
export function nextPersonAddress(pathname: string, search: string): string {
  const kept = search.replace(/^\?/, '').split('&').filter((part) => part !== '' && decodeURIComponent(part.split('=')[0]) !== 'lang');
  return kept.length > 0 ? `${pathname}?${kept.join('&')}` : pathname;
}
