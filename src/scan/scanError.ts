/** Why a scan file was refused. Each reason has one message written for the person loading
 * the file; the app shows it and leaves the current body untouched. */
export type ScanErrorReason =
  | 'too-large'
  | 'empty'
  | 'binary-garbage'
  | 'text-encoding'
  | 'unknown-format'
  | 'malformed'
  | 'truncated'
  | 'vertex-count'
  | 'vertex-order'
  | 'face-index'
  | 'non-finite'
  | 'implausible-size';

export class ScanError extends Error {
  constructor(readonly reason: ScanErrorReason, message: string) {
    super(message);
    this.name = 'ScanError';
  }
}

/** 64 MB: a registered scan of 13,348 vertices is about 1 MB as ASCII; anything this big is
 * a raw, unregistered scan or not a mesh at all, and parsing it would only waste memory. */
export const MAX_SCAN_BYTES = 64 * 1024 * 1024;
