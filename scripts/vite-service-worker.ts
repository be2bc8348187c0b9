/** Vite plugin: builds the service worker (src/sw/serviceWorker.ts) into dist/sw.js once the
 * page is written, with the list of files it stores at install and the build's version (the
 * sha256 of those files' names and bytes) written in. The list is every file of the build but
 * the model bundle (stored per manifest at run time), the worker itself and the gzip copies;
 * a new build changes sw.js, so the browser installs the new worker and its files as a whole. */
import { createHash } from 'node:crypto';
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join, relative, sep } from 'node:path';
import { build, type Plugin } from 'vite';

const WORKER_FILE = 'sw.js';

function walk(dir: string): string[] {
  return readdirSync(dir).flatMap((name) => {
    const path = join(dir, name);
    return statSync(path).isDirectory() ? walk(path) : [path];
  });
}

/** The files the worker stores at install, relative to the page, in a stable order. */
export function precacheList(outDir: string): string[] {
  return walk(outDir)
    .map((file) => relative(outDir, file).split(sep).join('/'))
    .filter((path) => !path.endsWith('.gz') && path !== WORKER_FILE && !path.startsWith('models/'))
    .sort();
}

export function serviceWorker(entry: string, outDir: string): Plugin {
  let building = false;
  return {
    name: 'tailorme-service-worker',
    apply: 'build',
    configResolved(config) {
      building = config.command === 'build' && !config.build.ssr;
    },
    async writeBundle() {
      if (!building) return;
      const files = precacheList(outDir);
      const version = createHash('sha256');
      for (const path of files) version.update(path).update('\0').update(readFileSync(join(outDir, path)));
      await build({
        configFile: false,
        logLevel: 'warn',
        publicDir: false,
        define: {
          __TAILORME_PRECACHE__: JSON.stringify(files),
          __TAILORME_APP_VERSION__: JSON.stringify(version.digest('hex').slice(0, 16)),
        },
        build: {
          outDir,
          emptyOutDir: false,
          copyPublicDir: false,
          target: 'es2022',
          lib: { entry, formats: ['iife'], name: 'tailormeServiceWorker', fileName: () => WORKER_FILE },
        },
      });
    },
  };
}
