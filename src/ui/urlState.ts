/** The body state in the URL hash, so a link reproduces the body:
 *   #v=1&sex=female&density=1010&z=<base64url of the code as little-endian float32>
 * float32 keeps the link short (~550 characters) and the round trip exact after the first
 * encode. */
import type { Sex } from '../model/bundleTypes';
import type { BodyState } from './bodyState';
import { t } from './i18n';
import type { StateCandidate } from './stateValidation';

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

/** What a hash holds: no body state, a state that cannot be read (with the reason), or a
 * state whose values are not yet checked against a model (stateValidation.checkBodyState). */
export type HashReading =
  | { kind: 'empty' }
  | { kind: 'broken'; problem: string }
  | { kind: 'state'; candidate: StateCandidate };

export function readStateHash(hash: string): HashReading {
  const params = new URLSearchParams(hash.replace(/^#/, ''));
  const sex = params.get('sex');
  const z = params.get('z');
  if (sex === null && z === null) return { kind: 'empty' };
  if (sex !== 'female' && sex !== 'male') return { kind: 'broken', problem: t('notes.linkNoModel', { sex: sex ?? t('notes.linkMissing') }) };
  if (!z) return { kind: 'broken', problem: t('notes.linkNoCode') };
  let bytes: Uint8Array;
  try {
    bytes = fromBase64Url(z);
  } catch {
    return { kind: 'broken', problem: t('notes.linkNotBase64') };
  }
  if (bytes.byteLength % 4 !== 0) {
    return { kind: 'broken', problem: t('notes.linkBytes', { bytes: bytes.byteLength }) };
  }
  const code = Array.from(new Float32Array(bytes.buffer, 0, bytes.byteLength / 4));
  const densityText = params.get('density');
  const densityKgPerM3 = densityText === null ? null : densityText.trim() === '' ? NaN : Number(densityText);
  return { kind: 'state', candidate: { sex, code, densityKgPerM3 } };
}

/** The sex a hash asks for, before the model (and so the code length) is known. */
export function sexInHash(hash: string): Sex | null {
  const sex = new URLSearchParams(hash.replace(/^#/, '')).get('sex');
  return sex === 'female' || sex === 'male' ? sex : null;
}
