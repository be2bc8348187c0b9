/** Clears what the browser holds for this origin on the person's behalf: localStorage,
 * sessionStorage, every IndexedDB database and every Cache Storage cache but the service
 * worker's own (the app's files and the model bundle, which hold nobody's data and keep the
 * page working offline). Clear-Site-Data would take the service worker and its caches too. */
import { isOfflineCache } from '../../sw/cacheNames';

export async function wipePersonStorage(): Promise<void> {
  localStorage.clear();
  sessionStorage.clear();
  if (typeof indexedDB !== 'undefined' && typeof indexedDB.databases === 'function') {
    const databases = await indexedDB.databases();
    await Promise.all(databases.map((database) => (database.name ? deleteDatabase(database.name) : Promise.resolve())));
  }
  if (typeof caches !== 'undefined') {
    for (const name of await caches.keys()) {
      if (!isOfflineCache(name)) await caches.delete(name);
    }
  }
}

/** Deletes one database. A connection still open in this page blocks the deletion until it
 * closes, which the fresh load that follows does: "blocked" is as good as done here. */
function deleteDatabase(name: string): Promise<void> {
  return new Promise((resolve, reject) => {
    const request = indexedDB.deleteDatabase(name);
    request.onsuccess = () => resolve();
    request.onblocked = () => resolve();
    request.onerror = () => reject(request.error ?? new Error(`the database ${name} could not be deleted`));
  });
}
