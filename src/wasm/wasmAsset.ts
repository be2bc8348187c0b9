/** The URL of the built kernels module (push-out and RBF warp), or null when `npm run build:wasm`
 * has not run (then the TypeScript references are used). A glob instead of a plain import keeps
 * `vite build` working without the file; `?url` keeps it a separate asset (a data: URL would
 * break the CSP). Nothing is fetched here: src/wasm/kernelBackend.ts fetches it when asked. */
const built = import.meta.glob('./build/kernels.wasm', { query: '?url', import: 'default', eager: true }) as Record<string, string>;

export const kernelsWasmUrl: string | null = built['./build/kernels.wasm'] ?? null;
