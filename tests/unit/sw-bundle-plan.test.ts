import { describe, expect, it } from 'vitest';
import { manifestFiles, servingBundle, staleBundles } from '../../src/sw/bundlePlan';
import { bundleCacheName, bundleKeyOf, isOfflineCache } from '../../src/sw/cacheNames';

const key = (c: string): string => c.repeat(64);

describe('which stored bundle serves a page', () => {
  const old = { key: key('a'), completedAt: 1000 };
  const newer = { key: key('b'), completedAt: 2000 };
  const partial = { key: key('c'), completedAt: null };

  it('nothing stored, or only a bundle still being stored: none serves', () => {
    expect(servingBundle([], null)).toBeNull();
    expect(servingBundle([partial], null)).toBeNull();
    expect(servingBundle([partial], partial.key)).toBeNull();
  });

  it('the newest complete one, unless the page was given another that is still stored', () => {
    expect(servingBundle([old, partial, newer], null)).toBe(newer);
    expect(servingBundle([old, partial, newer], old.key)).toBe(old);
    expect(servingBundle([partial, newer], old.key)).toBe(newer);
  });

  it('drops older complete bundles no page uses and partial ones the server no longer offers', () => {
    const all = [old, newer, partial];
    expect(staleBundles(all, newer.key, new Set(), partial.key)).toEqual([old]);
    expect(staleBundles(all, newer.key, new Set([old.key]), partial.key)).toEqual([]);
    expect(staleBundles(all, newer.key, new Set(), newer.key)).toEqual([old, partial]);
    // Offline (nothing offered): a partial bundle is kept for when the network is back.
    expect(staleBundles(all, newer.key, new Set(), null)).toEqual([old]);
    expect(staleBundles([partial], null, new Set(), null)).toEqual([]);
  });
});

describe('the bundle manifest as the worker reads it', () => {
  it('lists each file with its path, sha256 and size', () => {
    expect(manifestFiles({ version: 1, files: { 'female/model.json': { path: 'female/model.json', sha256: 'AB', bytes: 3 } } }))
      .toEqual([{ path: 'female/model.json', sha256: 'ab', bytes: 3 }]);
  });

  it('refuses a manifest without files or with an entry outside the bundle', () => {
    expect(() => manifestFiles({})).toThrow('lists no files');
    expect(() => manifestFiles(null)).toThrow('lists no files');
    expect(() => manifestFiles({ files: { x: { path: '../index.html', sha256: 'a', bytes: 1 } } })).toThrow('the entry of x');
    expect(() => manifestFiles({ files: { x: { path: 'x', bytes: 1 } } })).toThrow('the entry of x');
  });

  it('the committed manifest reads', async () => {
    const { readFileSync } = await import('node:fs');
    const files = manifestFiles(JSON.parse(readFileSync('public/models/manifest.json', 'utf8')));
    expect(files.length).toBeGreaterThan(10);
    expect(files.every((f) => /^[0-9a-f]{64}$/.test(f.sha256) && f.bytes > 0)).toBe(true);
  });
});

describe('cache names', () => {
  it('a bundle cache is named by its manifest sha256 and read back', () => {
    expect(bundleKeyOf(bundleCacheName(key('d')))).toBe(key('d'));
    expect(bundleKeyOf('tailorme-models-short')).toBeNull();
    expect(bundleKeyOf('tailorme-app-1')).toBeNull();
  });

  it('only the worker\'s own caches survive forgetting a person', () => {
    expect(isOfflineCache('tailorme-app-0123')).toBe(true);
    expect(isOfflineCache(bundleCacheName(key('e')))).toBe(true);
    expect(isOfflineCache('person-scan')).toBe(false);
    expect(isOfflineCache('tailorme-study')).toBe(false);
  });
});
