/** The service worker: the page works with the network off after one visit.
 *
 * - The app's files (the built page, scripts, styles, wasm, ORT's wasm, the example scans and
 *   protocols) are stored when it installs, in one cache per build; the page is served from it
 *   first, so a fresh load (as after forgetting a person) needs no network.
 * - The model bundle is stored per manifest, in a cache named by the sha256 of the manifest's
 *   bytes: files are stored as they are first fetched and the rest are fetched behind, each
 *   checked against the manifest (size and sha256) before it is kept. A page is given the
 *   manifest of the newest complete bundle, and its files from that bundle only; a newer
 *   manifest on the server is stored beside it and serves the next load once every file is in,
 *   so no page ever mixes two versions. The page checks every file again (src/model/assets.ts).
 *
 * The precache list and the build's version are written in by the build
 * (scripts/vite-service-worker.ts). */
import { manifestFiles, servingBundle, staleBundles, type ManifestFile, type StoredBundle } from './bundlePlan';
import { APP_CACHE_PREFIX, bundleCacheName, bundleKeyOf } from './cacheNames';
import { STATUS_REPLY, STATUS_REQUEST, type BundleStatus, type OfflineStatus } from './offlineMessages';
import { sha256Hex } from './sha256';

declare const __TAILORME_PRECACHE__: readonly string[];
declare const __TAILORME_APP_VERSION__: string;

const sw = self as unknown as ServiceWorkerGlobalScope;
const scopeUrl = sw.registration.scope;
const appCache = `${APP_CACHE_PREFIX}${__TAILORME_APP_VERSION__}`;
const modelsUrl = new URL('models/', scopeUrl).href;
const manifestUrl = `${modelsUrl}manifest.json`;
const indexUrl = new URL('index.html', scopeUrl).href;
/** Files a deployment edits in place: the network's copy first, the stored one offline. */
const networkFirst = new Set([new URL('kiosk.json', scopeUrl).href]);
/** Stored last in an app cache: its body is when that build was installed. */
const installedMarker = new URL('.installed', scopeUrl).href;
/** Stored last in a bundle's cache: its body is when the bundle became complete. */
const completeMarker = `${modelsUrl}.complete`;

/** The bundle each page or worker was given the manifest of (while this worker runs; after a
 * restart a client falls back to the newest complete bundle). */
const pinnedByClient = new Map<string, string>();
const storing = new Map<string, Promise<void>>();
const fetching = new Map<string, Promise<FetchedFile>>();
const manifests = new Map<string, ManifestFile[]>();
let lastProblem: string | null = null;

/** A file of the bundle that could not be stored (missing, or not as the manifest says). */
class BundleFileProblem extends Error {
  constructor(readonly file: string) {
    super(`${file} could not be stored for offline use`);
  }
}

interface FetchedFile {
  bytes: ArrayBuffer;
  init: ResponseInit;
  stored: boolean;
}

sw.addEventListener('install', (event) => {
  event.waitUntil((async () => {
    const cache = await caches.open(appCache);
    await Promise.all(__TAILORME_PRECACHE__.map(async (path) => {
      const url = new URL(path, scopeUrl).href;
      const response = await fetch(url, { cache: 'reload' });
      if (!response.ok) throw new Error(`cannot store ${path} for offline use (HTTP ${response.status})`);
      await cache.put(url, await storable(response));
    }));
    await cache.put(installedMarker, new Response(String(Date.now())));
    await sw.skipWaiting();
  })());
});

sw.addEventListener('activate', (event) => {
  event.waitUntil((async () => {
    // The build before this one is kept: a page still open on it (this worker takes it over at
    // once) may yet load a script or worker it has not loaded so far. Older ones go.
    const older: { name: string; installedAt: number }[] = [];
    for (const name of await caches.keys()) {
      if (!name.startsWith(APP_CACHE_PREFIX) || name === appCache) continue;
      const marker = await caches.match(installedMarker, { cacheName: name });
      older.push({ name, installedAt: marker ? Number(await marker.text()) : 0 });
    }
    older.sort((a, b) => b.installedAt - a.installedAt);
    for (const { name } of older.slice(1)) await caches.delete(name);
    await sw.clients.claim();
  })());
});

sw.addEventListener('fetch', (event) => {
  const { request } = event;
  if (request.method !== 'GET') return;
  const url = new URL(request.url);
  if (url.origin !== sw.location.origin) return;
  const href = `${url.origin}${url.pathname}`;
  if (href === manifestUrl) event.respondWith(serveManifest(event));
  else if (href.startsWith(modelsUrl)) event.respondWith(serveModelFile(event, href));
  else if (request.mode === 'navigate') event.respondWith(fromAppCache(indexUrl, request));
  else if (networkFirst.has(href)) event.respondWith(networkThenCache(request, href));
  else event.respondWith(fromAppCache(request.url, request));
});

sw.addEventListener('message', (event) => {
  const data: unknown = event.data;
  if (typeof data !== 'object' || data === null || (data as { type?: unknown }).type !== STATUS_REQUEST) return;
  const source = event.source;
  event.waitUntil((async () => {
    if (source) source.postMessage(await offlineStatus());
    const serving = servingBundle(await storedBundles(), null);
    await refreshBundle(serving?.key ?? null);
    if (source) source.postMessage(await offlineStatus());
  })());
});

/** A response as it can be stored and served again: its bytes already decoded, so the
 * transfer encoding of the server's copy is dropped; every other header (the page's CSP and
 * isolation headers among them) is kept. */
async function storable(response: Response): Promise<Response> {
  const headers = new Headers(response.headers);
  headers.delete('Content-Encoding');
  headers.delete('Content-Length');
  return new Response(await response.arrayBuffer(), { status: response.status, statusText: response.statusText, headers });
}

async function fromAppCache(key: string, request: Request): Promise<Response> {
  const hit = (await caches.match(key, { cacheName: appCache })) ?? (await caches.match(key));
  return hit ?? fetch(request);
}

async function networkThenCache(request: Request, href: string): Promise<Response> {
  let response: Response;
  try {
    response = await fetch(request);
  } catch (error) {
    const stored = await caches.match(href, { cacheName: appCache });
    if (stored) return stored;
    throw error;
  }
  const cache = await caches.open(appCache);
  if (response.ok) await cache.put(href, await storable(response.clone()));
  else if (response.status === 404) await cache.delete(href);
  return response;
}

function pin(clientId: string, key: string): void {
  if (clientId) pinnedByClient.set(clientId, key);
}

async function serveManifest(event: FetchEvent): Promise<Response> {
  const clientId = event.clientId || event.resultingClientId;
  const serving = servingBundle(await storedBundles(), pinnedByClient.get(clientId) ?? null);
  if (serving) {
    const stored = await caches.match(manifestUrl, { cacheName: bundleCacheName(serving.key) });
    if (stored) {
      pin(clientId, serving.key);
      event.waitUntil(refreshBundle(serving.key));
      return stored;
    }
  }
  const offered = await networkManifest();
  if (!offered) return Response.error();
  if (!offered.ok) return offered.response;
  pin(clientId, offered.key);
  event.waitUntil(storeBundle(offered.key, offered.bytes));
  return manifestResponse(offered.bytes);
}

async function serveModelFile(event: FetchEvent, href: string): Promise<Response> {
  const key = pinnedByClient.get(event.clientId) ?? servingBundle(await storedBundles(), null)?.key ?? null;
  const file = key === null ? undefined : (await bundleFiles(key))?.find((f) => `${modelsUrl}${f.path}` === href);
  if (key === null || !file) return fetch(event.request);
  const hit = await caches.match(href, { cacheName: bundleCacheName(key) });
  if (hit) return hit;
  const fetched = await fetchFile(key, file);
  return new Response(fetched.bytes.slice(0), fetched.init);
}

type OfferedManifest = { ok: true; key: string; bytes: ArrayBuffer } | { ok: false; response: Response };

async function networkManifest(): Promise<OfferedManifest | null> {
  let response: Response;
  try {
    response = await fetch(manifestUrl, { cache: 'no-cache' });
  } catch {
    return null;
  }
  if (!response.ok) return { ok: false, response };
  const bytes = await response.arrayBuffer();
  return { ok: true, key: await sha256Hex(bytes), bytes };
}

function manifestResponse(bytes: ArrayBuffer): Response {
  return new Response(bytes.slice(0), { headers: { 'Content-Type': 'application/json' } });
}

/** Checks the server's manifest behind a page served from a stored bundle: a new one is stored
 * beside it; bundles no longer needed are dropped. */
async function refreshBundle(serving: string | null): Promise<void> {
  const offered = await networkManifest();
  if (offered?.ok && offered.key !== serving) await storeBundle(offered.key, offered.bytes);
  else if (serving !== null) await storeBundle(serving, null);
  await dropStale(serving, offered?.ok ? offered.key : null);
}

/** Stores every file of a bundle not yet stored (one run per bundle at a time). */
function storeBundle(key: string, manifestBytes: ArrayBuffer | null): Promise<void> {
  let run = storing.get(key);
  if (!run) {
    run = fillBundle(key, manifestBytes)
      .catch((error: unknown) => {
        lastProblem = error instanceof BundleFileProblem ? error.file : 'models/manifest.json';
      })
      .finally(() => {
        storing.delete(key);
        void broadcastStatus();
      });
    storing.set(key, run);
  }
  return run;
}

async function fillBundle(key: string, manifestBytes: ArrayBuffer | null): Promise<void> {
  const cache = await caches.open(bundleCacheName(key));
  if (await cache.match(completeMarker)) return;
  if (!(await cache.match(manifestUrl))) {
    if (!manifestBytes) return;
    await cache.put(manifestUrl, manifestResponse(manifestBytes));
  }
  const files = await bundleFiles(key);
  if (!files) return;
  for (const file of files) {
    if (await cache.match(`${modelsUrl}${file.path}`)) continue;
    const fetched = await fetchFile(key, file);
    if (!fetched.stored) throw new BundleFileProblem(`models/${file.path}`);
    await broadcastStatus();
  }
  await cache.put(completeMarker, new Response(String(Date.now())));
  lastProblem = null;
}

/** One network fetch per file at a time, shared by the page's request and the fill behind it;
 * the file is stored only when its size and sha256 match the manifest, and answered as the
 * server sent it either way (the page then names the broken file itself). */
function fetchFile(key: string, file: ManifestFile): Promise<FetchedFile> {
  const url = `${modelsUrl}${file.path}`;
  const id = `${key} ${url}`;
  let pending = fetching.get(id);
  if (!pending) {
    pending = (async (): Promise<FetchedFile> => {
      const response = await fetch(url, { cache: 'no-cache' });
      const bytes = await response.arrayBuffer();
      const init: ResponseInit = { status: response.status, statusText: response.statusText,
        headers: { 'Content-Type': response.headers.get('Content-Type') ?? 'application/octet-stream' } };
      const stored = response.ok && bytes.byteLength === file.bytes && (await sha256Hex(bytes)) === file.sha256;
      if (stored) await (await caches.open(bundleCacheName(key))).put(url, new Response(bytes.slice(0), init));
      return { bytes, init, stored };
    })().finally(() => fetching.delete(id));
    fetching.set(id, pending);
  }
  return pending;
}

async function bundleFiles(key: string): Promise<ManifestFile[] | null> {
  const known = manifests.get(key);
  if (known) return known;
  const stored = await caches.match(manifestUrl, { cacheName: bundleCacheName(key) });
  if (!stored) return null;
  const files = manifestFiles(JSON.parse(await stored.text()));
  manifests.set(key, files);
  return files;
}

async function storedBundles(): Promise<StoredBundle[]> {
  const bundles: StoredBundle[] = [];
  for (const name of await caches.keys()) {
    const key = bundleKeyOf(name);
    if (key === null) continue;
    const marker = await caches.match(completeMarker, { cacheName: name });
    bundles.push({ key, completedAt: marker ? Number(await marker.text()) : null });
  }
  return bundles;
}

async function dropStale(serving: string | null, offered: string | null): Promise<void> {
  const inUse = new Set<string>();
  for (const [clientId, key] of pinnedByClient) {
    if (await sw.clients.get(clientId)) inUse.add(key);
    else pinnedByClient.delete(clientId);
  }
  for (const stale of staleBundles(await storedBundles(), serving, inUse, offered)) {
    if (storing.has(stale.key)) continue;
    await caches.delete(bundleCacheName(stale.key));
    manifests.delete(stale.key);
  }
}

async function offlineStatus(): Promise<OfflineStatus> {
  const bundles = await storedBundles();
  const shown = servingBundle(bundles, null) ?? bundles.find((b) => storing.has(b.key)) ?? bundles[0] ?? null;
  let bundle: BundleStatus | null = null;
  if (shown) {
    const files = (await bundleFiles(shown.key)) ?? [];
    const cache = await caches.open(bundleCacheName(shown.key));
    const stored = new Set((await cache.keys()).map((r) => r.url));
    bundle = { key: shown.key, filesTotal: files.length, filesStored: files.filter((f) => stored.has(`${modelsUrl}${f.path}`)).length,
      complete: shown.completedAt !== null };
  }
  return { type: STATUS_REPLY, appVersion: __TAILORME_APP_VERSION__, bundle, problem: lastProblem };
}

async function broadcastStatus(): Promise<void> {
  const status = await offlineStatus();
  for (const client of await sw.clients.matchAll({ type: 'window' })) client.postMessage(status);
}
