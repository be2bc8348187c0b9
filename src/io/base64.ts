/** Typed arrays from the bundle's base64 fields (little-endian, as numpy writes them). */

function bytesFromBase64(text: string): Uint8Array {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

/** Copies into a fresh, aligned buffer so the typed view never sees a misaligned offset. */
export function decodeFloat32(text: string): Float32Array {
  const bytes = bytesFromBase64(text);
  return new Float32Array(bytes.buffer, 0, bytes.byteLength >> 2);
}

export function decodeFloat64(text: string): Float64Array {
  const bytes = bytesFromBase64(text);
  return new Float64Array(bytes.buffer, 0, bytes.byteLength >> 3);
}

export function decodeInt32(text: string): Int32Array {
  const bytes = bytesFromBase64(text);
  return new Int32Array(bytes.buffer, 0, bytes.byteLength >> 2);
}

export function decodeUint16(text: string): Uint16Array {
  const bytes = bytesFromBase64(text);
  return new Uint16Array(bytes.buffer, 0, bytes.byteLength >> 1);
}

export function decodeUint8(text: string): Uint8Array {
  return bytesFromBase64(text);
}

export function encodeBase64(bytes: Uint8Array): string {
  let binary = '';
  const step = 0x8000;
  for (let i = 0; i < bytes.length; i += step) {
    binary += String.fromCharCode(...bytes.subarray(i, i + step));
  }
  return btoa(binary);
}
