import { describe, expect, it } from 'vitest';
import { renderSettings, renderTierOf } from '../../src/view/renderTier';

describe('render tier', () => {
  it('names the CPU rasterizers software', () => {
    for (const name of [
      'ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero) (0x0000C0DE)), SwiftShader driver)',
      'Google SwiftShader',
      'llvmpipe (LLVM 15.0.6, 256 bits)',
      'ANGLE (Mesa, llvmpipe (LLVM 19.1.7 256 bits), OpenGL 4.5)',
      'softpipe',
      'ANGLE (Microsoft, Microsoft Basic Render Driver Direct3D11 vs_5_0 ps_5_0, D3D11)',
    ]) expect(renderTierOf(name), name).toBe('software');
  });

  it('counts GPUs, and names that say nothing, as GPUs', () => {
    for (const name of [
      'ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 (0x00002503) Direct3D11 vs_5_0 ps_5_0, D3D11)',
      'ANGLE (Intel, Mesa Intel(R) UHD Graphics 620 (KBL GT2), OpenGL 4.6)',
      'Apple M1',
      'Mali-G78',
      'WebKit WebGL',
      '',
      null,
    ]) expect(renderTierOf(name), String(name)).toBe('gpu');
  });

  it('draws the GPU view as before and the software view cheaper', () => {
    expect(renderSettings('gpu')).toEqual({ antialias: true, maxPixelRatio: 2, boneCellSizes: [0], boneMaxCellPixels: 0,
      skinSheen: true });
    const software = renderSettings('software');
    expect(software.antialias).toBe(false);
    expect(software.maxPixelRatio).toBe(1);
    expect(software.skinSheen).toBe(false);
    expect(software.boneCellSizes[0]).toBe(0);
    for (let i = 1; i < software.boneCellSizes.length; i++) {
      expect(software.boneCellSizes[i]).toBeGreaterThan(software.boneCellSizes[i - 1]);
    }
  });
});
