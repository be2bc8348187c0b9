/** Compiles src/wasm/assembly/pushOut.ts (push-out and RBF warp, one module) with the exact command of
 * `npm run build:wasm`, to a temp file, for the tests that compare it with the TypeScript. */
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export function compileWasm(): Uint8Array<ArrayBuffer> {
  const script: string = JSON.parse(readFileSync('package.json', 'utf8')).scripts['build:wasm'];
  const out = join(mkdtempSync(join(tmpdir(), 'kernels-')), 'kernels.wasm');
  const args = script.replace(/^asc\s+/, '').replace(/-o\s+\S+/, `-o ${out}`).split(/\s+/);
  execFileSync(join('node_modules', '.bin', 'asc'), args, { stdio: 'pipe' });
  return new Uint8Array(readFileSync(out));
}
