/** Vite plugin: gzip the production build once (closeBundle) and let `vite preview` serve the
 * .gz sibling to clients that accept gzip. The ORT wasm (14.8 MB) travels as ~3.8 MB; the
 * bundle's base64 JSON shrinks too. The app sees the same bytes (fetch decodes), so the sha256
 * checks are unchanged. */
import { createReadStream, existsSync, readdirSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { extname, join, normalize } from 'node:path';
import { gzipSync } from 'node:zlib';
import type { Plugin } from 'vite';

const COMPRESSIBLE = new Set(['.js', '.mjs', '.css', '.html', '.json', '.wasm', '.onnx', '.svg']);
const TYPES: Record<string, string> = {
  '.js': 'text/javascript', '.mjs': 'text/javascript', '.css': 'text/css', '.html': 'text/html',
  '.json': 'application/json', '.wasm': 'application/wasm', '.onnx': 'application/octet-stream', '.svg': 'image/svg+xml',
};

function walk(dir: string): string[] {
  return readdirSync(dir).flatMap((name) => {
    const path = join(dir, name);
    return statSync(path).isDirectory() ? walk(path) : [path];
  });
}

export function precompressed(outDir: string, headers: Record<string, string>): Plugin {
  let building = false;
  return {
    name: 'tailorme-precompressed',
    configResolved(config) {
      building = config.command === 'build';
    },
    closeBundle() {
      if (!building) return;
      for (const file of walk(outDir)) {
        if (!COMPRESSIBLE.has(extname(file)) || statSync(file).size < 1024) continue;
        writeFileSync(`${file}.gz`, gzipSync(readFileSync(file), { level: 9 }));
      }
    },
    configurePreviewServer(server) {
      server.middlewares.use((request, response, next) => {
        const accepts = String(request.headers['accept-encoding'] ?? '').includes('gzip');
        const path = decodeURIComponent((request.url ?? '/').split('?')[0]);
        const file = normalize(join(outDir, path.endsWith('/') ? `${path}index.html` : path));
        if (!accepts || !file.startsWith(outDir) || !existsSync(`${file}.gz`)) return next();
        for (const [name, value] of Object.entries(headers)) response.setHeader(name, value);
        response.setHeader('Content-Type', TYPES[extname(file)] ?? 'application/octet-stream');
        response.setHeader('Content-Encoding', 'gzip');
        response.setHeader('Vary', 'Accept-Encoding');
        // Files under assets/ carry a content hash in their name, so they never change: a second
        // fetch of one (the wrap decoder's worker loads ORT's wasm after the model worker) is
        // served from the browser's cache. Everything else is checked again.
        const hashed = path.startsWith('/assets/');
        response.setHeader('Cache-Control', hashed ? 'public, max-age=31536000, immutable' : 'no-cache');
        response.setHeader('Content-Length', String(statSync(`${file}.gz`).size));
        createReadStream(`${file}.gz`).pipe(response);
      });
    },
  };
}
