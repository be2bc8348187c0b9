/** Which stored model bundle serves a page, and which are left over: pure rules, apart from
 * Cache Storage, so they are tested in node. */

export interface StoredBundle {
  /** sha256 of the manifest's bytes. */
  key: string;
  /** When the last of its files was stored (ms since the epoch); null while files are missing. */
  completedAt: number | null;
}

/** The bundle a page that asks for the manifest now is served from: the one it was given
 * before (still stored) if any, else the newest complete one. A bundle still being stored
 * serves nothing until complete, so the page never mixes two versions. */
export function servingBundle(bundles: readonly StoredBundle[], pinned: string | null): StoredBundle | null {
  const complete = bundles.filter((b) => b.completedAt !== null);
  const kept = pinned === null ? undefined : complete.find((b) => b.key === pinned);
  if (kept) return kept;
  return complete.reduce<StoredBundle | null>((newest, b) => (newest === null || (b.completedAt ?? 0) > (newest.completedAt ?? 0) ? b : newest), null);
}

/** Bundles to delete: complete ones older than the serving one that no open page uses, and
 * incomplete ones of a manifest the server no longer offers. */
export function staleBundles(bundles: readonly StoredBundle[], serving: string | null, inUse: ReadonlySet<string>,
  offered: string | null): StoredBundle[] {
  return bundles.filter((b) => {
    if (b.key === serving || inUse.has(b.key) || b.key === offered) return false;
    if (b.completedAt === null) return offered !== null;
    return serving !== null;
  });
}

export interface ManifestFile {
  path: string;
  sha256: string;
  bytes: number;
}

/** The files a manifest lists, checked enough to be fetched (the page checks them again). */
export function manifestFiles(manifest: unknown): ManifestFile[] {
  const files = (manifest as { files?: unknown } | null)?.files;
  if (typeof files !== 'object' || files === null) throw new Error('manifest.json lists no files');
  return Object.entries(files as Record<string, unknown>).map(([name, entry]) => {
    const { path, sha256, bytes } = (entry ?? {}) as Partial<ManifestFile>;
    if (typeof path !== 'string' || path.includes('..') || path.startsWith('/') || typeof sha256 !== 'string'
      || typeof bytes !== 'number') {
      throw new Error(`manifest.json: the entry of ${name} needs a relative path, a sha256 and a size in bytes`);
    }
    return { path, sha256: sha256.toLowerCase(), bytes };
  });
}
