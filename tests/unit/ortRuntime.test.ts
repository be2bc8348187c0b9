import { describe, expect, it } from 'vitest';
import { ortRuntime } from '../../src/model/decoderSession';
import { requestedOrtThreads } from '../../src/model/bodyModelClient';

describe('ORT thread choice', () => {
  it('uses threads only on a cross-origin isolated page', () => {
    expect(ortRuntime(4, false, 8).threads).toBe(1);
    expect(ortRuntime(4, false, 8).note).toMatch(/not cross-origin isolated/);
    expect(ortRuntime(4, true, 8).threads).toBe(4);
  });

  it('defaults to half the cores, at most 4, never more than the cores', () => {
    expect(ortRuntime(null, true, 2).threads).toBe(1);
    expect(ortRuntime(null, true, 4).threads).toBe(2);
    expect(ortRuntime(null, true, 16).threads).toBe(4);
    expect(ortRuntime(8, true, 2).threads).toBe(2);
  });

  it('reads ?threads=N from the address', () => {
    expect(requestedOrtThreads('?threads=2')).toBe(2);
    expect(requestedOrtThreads('')).toBeNull();
    expect(requestedOrtThreads('?threads=zero')).toBeNull();
    expect(requestedOrtThreads('?threads=0')).toBeNull();
  });
});
