/** Loading the one built module (push-out and RBF warp live in `kernels.wasm`), shared by its
 * JS sides so both fetch and instantiate it the same way, with errors naming what failed.
 * Each JS side keeps the compiled module: an instance whose call trapped or aborted may have
 * left its allocator and buffers broken, so it is replaced by a fresh instance of the module. */

/** A call into a WebAssembly kernel that trapped or aborted; its instance was replaced, so the
 * next call starts afresh. The trap itself is the `cause`. */
export class WasmKernelError extends Error {
  constructor(message: string, options?: { cause?: unknown }) {
    super(message, options);
    this.name = 'WasmKernelError';
  }
}

/** The module's `abort(message, file, line, column)`: its strings are UTF-16 in its memory, the
 * byte length in the 4 bytes before them (AssemblyScript's object header). */
function imports(what: string, memory: () => WebAssembly.Memory | null): WebAssembly.Imports {
  const text = (pointer: number): string => {
    const buffer = memory()?.buffer;
    if (!buffer || pointer < 4 || pointer > buffer.byteLength) return '';
    try {
      const length = Math.min(new DataView(buffer).getUint32(pointer - 4, true), 512) & ~1;
      return String.fromCharCode(...new Uint16Array(buffer.slice(pointer, pointer + length)));
    } catch {
      return '';
    }
  };
  return {
    env: {
      abort: (message: number, file: number, line: number, column: number) => {
        const said = text(message);
        const where = text(file);
        throw new Error(`${what} wasm aborted${said ? `: ${said}` : ''}${where ? ` (${where}:${line}:${column})` : ''}`);
      },
    },
  };
}

export async function compileWasmModule(bytes: BufferSource): Promise<WebAssembly.Module> {
  return WebAssembly.compile(bytes);
}

/** A fresh instance of a compiled module, made synchronously (the workers that run the
 * kernels may; the module is small). */
export function instantiateModule(module: WebAssembly.Module, what: string): WebAssembly.Exports {
  let memory: WebAssembly.Memory | null = null;
  const instance = new WebAssembly.Instance(module, imports(what, () => memory));
  memory = instance.exports.memory as WebAssembly.Memory;
  return instance.exports;
}

/** The first instance of a compiled module, made asynchronously (allowed on any thread). */
export async function instantiateModuleAsync(module: WebAssembly.Module, what: string): Promise<WebAssembly.Exports> {
  let memory: WebAssembly.Memory | null = null;
  const instance = await WebAssembly.instantiate(module, imports(what, () => memory));
  memory = instance.exports.memory as WebAssembly.Memory;
  return instance.exports;
}

export async function instantiateWasm(bytes: BufferSource, what: string): Promise<WebAssembly.Exports> {
  return instantiateModuleAsync(await compileWasmModule(bytes), what);
}

export async function fetchWasmBytes(url: string, what: string): Promise<ArrayBuffer> {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${what} wasm missing (HTTP ${response.status})`);
  return response.arrayBuffer();
}
