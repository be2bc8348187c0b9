/** The URL of the built push-out module, or null when `npm run build:wasm` has not run (then
 * the TypeScript reference is used). A glob instead of a plain import keeps `vite build`
 * working without the file; `?url` keeps it a separate asset (a data: URL would break the CSP). */
const built = import.meta.glob('./build/pushout.wasm', { query: '?url', import: 'default', eager: true }) as Record<string, string>;

export const pushOutWasmUrl: string | null = built['./build/pushout.wasm'] ?? null;
