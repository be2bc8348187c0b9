/** Vite: the app lives in web/ (index.html) and src/; the asset bundle is served from public/.
 * Cross-origin isolation headers let ORT use threads when asked; the CSP keeps every request
 * on the page's own origin (the app works offline and never uploads a scan). */
import { defineConfig } from 'vite';
import { fileURLToPath } from 'node:url';
import { precompressed } from './scripts/vite-precompress';
import { serviceWorker } from './scripts/vite-service-worker';

const root = fileURLToPath(new URL('./web', import.meta.url));
const outDir = fileURLToPath(new URL('./dist', import.meta.url));
// TAILORME_PUBLIC_DIR serves another bundle (a folder holding models/) without touching public/.
const publicDir = process.env.TAILORME_PUBLIC_DIR ?? fileURLToPath(new URL('./public', import.meta.url));
const isolation = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};
const contentSecurityPolicy = [
  "default-src 'self'",
  "script-src 'self' 'wasm-unsafe-eval'",
  "worker-src 'self' blob:",
  "connect-src 'self'",
  "img-src 'self' data: blob:",
  "style-src 'self' 'unsafe-inline'",
  "object-src 'none'",
  "base-uri 'none'",
].join('; ');

const previewHeaders = { ...isolation, 'Content-Security-Policy': contentSecurityPolicy };

export default defineConfig({
  root,
  // The service worker is built after the page (it lists the page's files) and before the gzip pass.
  plugins: [serviceWorker(fileURLToPath(new URL('./src/sw/serviceWorker.ts', import.meta.url)), outDir), precompressed(outDir, previewHeaders)],
  // The page lives in web/, the code in src/: "/src/..." in index.html means the repository's src/.
  resolve: { alias: [{ find: /^\/src\//, replacement: fileURLToPath(new URL('./src/', import.meta.url)) }] },
  publicDir,
  base: './',
  build: {
    outDir,
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1500,
    // Never inline wasm as data: URLs (the CSP would block them).
    assetsInlineLimit: (file) => (file.endsWith('.wasm') ? false : undefined),
  },
  worker: { format: 'es' },
  optimizeDeps: { exclude: ['onnxruntime-web'] },
  server: { host: '127.0.0.1', port: 5173, headers: isolation },
  preview: {
    host: '127.0.0.1',
    port: 4173,
    strictPort: true,
    headers: previewHeaders,
  },
});
