/** Loading the one built module (push-out and RBF warp live in `pushout.wasm`), shared by its
 * JS sides so both fetch and instantiate it the same way, with errors naming what failed. */

export async function instantiateWasm(bytes: BufferSource, what: string): Promise<WebAssembly.Exports> {
  const { instance } = await WebAssembly.instantiate(bytes, {
    env: { abort: () => { throw new Error(`${what} wasm aborted`); } },
  });
  return instance.exports;
}

export async function fetchWasmBytes(url: string, what: string): Promise<ArrayBuffer> {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${what} wasm missing (HTTP ${response.status})`);
  return response.arrayBuffer();
}
