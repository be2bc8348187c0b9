/** The body state in the URL hash, so a link reproduces the body:
 *   #v=1&sex=female&density=1010&z=<base64url of the code as little-endian float32>
 * float32 keeps the link short (~550 characters) and the round trip exact after the first
 * encode. */
import type { Sex } from '../model/bundleTypes';
import { DEFAULT_DENSITY_KG_PER_M3, type BodyState } from './bodyState';

function toBase64Url(bytes: Uint8Array): string {
  let binary = '';
  for (const byte of bytes) binary += String.fromCharCode(byte);
  return btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

function fromBase64Url(text: string): Uint8Array {
  const padded = text.replace(/-/g, '+').replace(/_/g, '/') + '='.repeat((4 - (text.length % 4)) % 4);
  const binary = atob(padded);
  return Uint8Array.from(binary, (c) => c.charCodeAt(0));
}

export function encodeStateHash(state: BodyState): string {
  const code = new Float32Array(state.code);
  const params = new URLSearchParams({
    v: '1',
    sex: state.sex,
    density: String(state.densityKgPerM3),
    z: toBase64Url(new Uint8Array(code.buffer)),
  });
  return `#${params.toString()}`;
}

/** The state a hash describes, or null if it describes none (missing or malformed). */
export function decodeStateHash(hash: string, codeLength: number): BodyState | null {
  const params = new URLSearchParams(hash.replace(/^#/, ''));
  const sex = params.get('sex');
  const z = params.get('z');
  if ((sex !== 'female' && sex !== 'male') || !z) return null;
  let bytes: Uint8Array;
  try {
    bytes = fromBase64Url(z);
  } catch {
    return null;
  }
  if (bytes.byteLength !== codeLength * 4) return null;
  const code = Array.from(new Float32Array(bytes.buffer, 0, codeLength));
  if (!code.every(Number.isFinite)) return null;
  const density = Number(params.get('density') ?? DEFAULT_DENSITY_KG_PER_M3);
  return {
    sex: sex as Sex,
    code,
    densityKgPerM3: Number.isFinite(density) && density > 0 ? density : DEFAULT_DENSITY_KG_PER_M3,
  };
}

/** The sex a hash asks for, before the model (and so the code length) is known. */
export function sexInHash(hash: string): Sex | null {
  const sex = new URLSearchParams(hash.replace(/^#/, '')).get('sex');
  return sex === 'female' || sex === 'male' ? sex : null;
}
