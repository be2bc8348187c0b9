/** Reads files of the committed asset bundle (public/models/) for node tests. */
import { existsSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

export const modelsDir = fileURLToPath(new URL('../../public/models/', import.meta.url));
export const sexes = ['female', 'male'] as const;

export function bundlePath(relative: string): string {
  return modelsDir + relative;
}

export function hasBundleFile(relative: string): boolean {
  return existsSync(bundlePath(relative));
}

export function readBundleJson<T>(relative: string): T {
  return JSON.parse(readFileSync(bundlePath(relative), 'utf8')) as T;
}
