/** The page's side of offline use: registers the service worker (src/sw/serviceWorker.ts,
 * built to sw.js beside the page; only in the production build), asks the browser to keep the
 * stored files under storage pressure, and shows in one line whether the app and its model
 * are stored on this device. */
import { isOfflineStatus, STATUS_REQUEST, type OfflineStatus } from '../../sw/offlineMessages';
import { onLanguageChange, t } from '../i18n';

export interface OfflineStore {
  /** The last status the worker sent (null before any). */
  readonly status: OfflineStatus | null;
}

/** Starts the offline store and shows its state in `line` (a status element). */
export function mountOfflineStore(line: HTMLElement): OfflineStore {
  const store: { status: OfflineStatus | null } = { status: null };
  if (!import.meta.env.PROD) return store;
  const container = navigator.serviceWorker as ServiceWorkerContainer | undefined;
  if (!container) {
    show(line, 'unavailable', t('kiosk.offlineUnavailable'));
    return store;
  }
  let unavailable = false;
  const words = (): void => {
    if (unavailable) show(line, 'unavailable', t('kiosk.offlineUnavailable'));
    else if (store.status) describe(line, store.status);
  };
  const fail = (): void => {
    unavailable = true;
    words();
  };
  onLanguageChange(words);
  container.addEventListener('message', (event: MessageEvent<unknown>) => {
    if (!isOfflineStatus(event.data)) return;
    store.status = event.data;
    words();
  });
  // The active worker answers whether or not it controls this page yet (it does not on the
  // first visit, until it claims it); asking is also what makes it store the bundle.
  const ask = (worker: ServiceWorker | null | undefined): void => worker?.postMessage({ type: STATUS_REQUEST });
  container.addEventListener('controllerchange', () => ask(container.controller));
  container.register(new URL('./sw.js', document.baseURI), { scope: './' })
    .then(async (registration: ServiceWorkerRegistration | undefined) => {
      // A browser that blocks service workers may answer with no registration at all.
      if (!registration) {
        fail();
        return;
      }
      // A worker that cannot store the app's files never becomes active: say so.
      const installing = registration.installing;
      installing?.addEventListener('statechange', () => {
        if (installing.state === 'redundant' && !registration.active) fail();
      });
      ask((await container.ready).active);
      // Without it the browser may drop the stored model when the disk runs short.
      await navigator.storage?.persist?.().catch(() => false);
    }, fail);
  return store;
}

function describe(line: HTMLElement, status: OfflineStatus): void {
  const bundle = status.bundle;
  if (bundle?.complete) show(line, 'ready', t('kiosk.offlineReady'));
  else if (status.problem) show(line, 'problem', t('kiosk.offlineFileProblem', { file: status.problem }));
  else if (bundle) show(line, 'storing', t('kiosk.offlineStoring', { stored: bundle.filesStored, total: bundle.filesTotal }));
}

function show(line: HTMLElement, state: string, text: string): void {
  line.hidden = false;
  line.dataset.offline = state;
  line.textContent = text;
}
