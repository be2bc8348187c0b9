/** The names of the service worker's caches, shared with the page: forgetting a person clears
 * every cache but these two kinds (the app's files and the model bundle hold nobody's data). */
export const APP_CACHE_PREFIX = 'tailorme-app-';
export const MODEL_CACHE_PREFIX = 'tailorme-models-';

/** A cache the service worker keeps for offline use. */
export function isOfflineCache(name: string): boolean {
  return name.startsWith(APP_CACHE_PREFIX) || name.startsWith(MODEL_CACHE_PREFIX);
}

/** The cache of one model bundle, named by the sha256 of its manifest's bytes, so two versions
 * of the bundle never share a cache. */
export function bundleCacheName(manifestSha256: string): string {
  return `${MODEL_CACHE_PREFIX}${manifestSha256}`;
}

/** The manifest's sha256 a bundle cache is named by, or null for another cache. */
export function bundleKeyOf(cacheName: string): string | null {
  if (!cacheName.startsWith(MODEL_CACHE_PREFIX)) return null;
  const key = cacheName.slice(MODEL_CACHE_PREFIX.length);
  return /^[0-9a-f]{64}$/.test(key) ? key : null;
}
