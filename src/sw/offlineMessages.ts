/** What the page and the service worker say to each other about offline use. */

/** The page asks for the offline state (and so that the bundle is completed if it is not). */
export const STATUS_REQUEST = 'tailorme-offline-status-request';
export const STATUS_REPLY = 'tailorme-offline-status';

export interface BundleStatus {
  /** sha256 of the manifest the bundle was stored from. */
  key: string;
  filesStored: number;
  filesTotal: number;
  complete: boolean;
}

export interface OfflineStatus {
  type: typeof STATUS_REPLY;
  /** The app's files are stored (the worker holding them is active). */
  appVersion: string;
  /** The bundle the page is served from, or the one being stored; null before any. */
  bundle: BundleStatus | null;
  /** The bundle file that could not be stored last time (e.g. "models/female/fit.onnx"). */
  problem: string | null;
}

export function isOfflineStatus(data: unknown): data is OfflineStatus {
  return typeof data === 'object' && data !== null && (data as { type?: unknown }).type === STATUS_REPLY;
}
