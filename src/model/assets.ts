/** Fetching the asset bundle with integrity checks: every file is listed in manifest.json with
 * its sha256 and size, and is verified before use, so a corrupt, truncated or missing file
 * stops the app with a message naming that file instead of a confusing failure later. */
import type { Manifest } from './bundleTypes';

export class AssetError extends Error {
  constructor(readonly file: string, message: string) {
    super(message);
    this.name = 'AssetError';
  }
}

async function fetchBytes(url: string, file: string): Promise<ArrayBuffer> {
  let response: Response;
  try {
    response = await fetch(url, { cache: 'no-cache' });
  } catch (error) {
    throw new AssetError(file, `could not fetch ${file}: ${String(error)}`);
  }
  if (!response.ok) throw new AssetError(file, `missing model file ${file} (HTTP ${response.status})`);
  return response.arrayBuffer();
}

export async function sha256Hex(bytes: ArrayBuffer): Promise<string> {
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', bytes));
  return Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join('');
}

export async function fetchManifest(modelsUrl: string): Promise<Manifest> {
  const bytes = await fetchBytes(`${modelsUrl}manifest.json`, 'manifest.json');
  let manifest: Manifest;
  try {
    manifest = JSON.parse(new TextDecoder().decode(bytes)) as Manifest;
  } catch {
    throw new AssetError('manifest.json', 'manifest.json is not valid JSON');
  }
  if (typeof manifest.files !== 'object' || manifest.files === null) {
    throw new AssetError('manifest.json', 'manifest.json lists no files');
  }
  return manifest;
}

/** Downloads and byte-checks one bundle file, e.g. "female/decoder.onnx". */
export class VerifiedAssets {
  bytesFetched = 0;

  constructor(private readonly modelsUrl: string, private readonly manifest: Manifest) {}

  async bytes(file: string): Promise<ArrayBuffer> {
    const entry = this.manifest.files[file];
    if (!entry) throw new AssetError(file, `model file ${file} is not listed in manifest.json`);
    const bytes = await fetchBytes(`${this.modelsUrl}${entry.path}`, file);
    this.bytesFetched += bytes.byteLength;
    if (bytes.byteLength !== entry.bytes) {
      throw new AssetError(file, `model file ${file} is corrupt: ${bytes.byteLength} bytes, manifest says ${entry.bytes}`);
    }
    const digest = await sha256Hex(bytes);
    if (digest !== entry.sha256) {
      throw new AssetError(file, `model file ${file} is corrupt: sha256 ${digest.slice(0, 12)}… does not match the manifest`);
    }
    return bytes;
  }

  async json<T>(file: string): Promise<T> {
    const bytes = await this.bytes(file);
    try {
      return JSON.parse(new TextDecoder().decode(bytes)) as T;
    } catch {
      throw new AssetError(file, `model file ${file} is not valid JSON`);
    }
  }
}
