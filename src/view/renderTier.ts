/** Which drawing the view can afford. Kiosks often have no capable GPU, and the browser then
 * draws WebGL on the CPU (SwiftShader in Chromium, llvmpipe or softpipe in Mesa, WARP on
 * Windows). There every pixel and every triangle costs CPU time shared with the model's
 * workers, so the view draws the same scene more cheaply: no multisampling, one device pixel per
 * CSS pixel, coarser bones when they are small on screen, and the skin without its sheen. On a
 * GPU nothing of this changes. */

export type RenderTier = 'gpu' | 'software';

/** Renderer names (WEBGL_debug_renderer_info's UNMASKED_RENDERER_WEBGL, or RENDERER) of
 * rasterizers that run on the CPU. */
const SOFTWARE_RENDERERS = /swiftshader|llvmpipe|softpipe|lavapipe|software rasterizer|microsoft basic render driver/i;

/** 'software' when the renderer's name is one of the CPU rasterizers; a name that says nothing
 * (null, empty, or a browser's masked 'WebKit WebGL') counts as a GPU. */
export function renderTierOf(rendererName: string | null): RenderTier {
  return rendererName && SOFTWARE_RENDERERS.test(rendererName) ? 'software' : 'gpu';
}

export interface RenderSettings {
  antialias: boolean;
  /** The highest device pixel ratio drawn. */
  maxPixelRatio: number;
  /** Bone cell sizes in metres, finest first; 0 is the full mesh (see meshDetail.ts). */
  boneCellSizes: readonly number[];
  /** The coarsest bones whose cell spans at most this many device pixels are drawn. */
  boneMaxCellPixels: number;
  /** The skin's sheen (a second lobe of the physical material, per pixel). */
  skinSheen: boolean;
}

export function renderSettings(tier: RenderTier): RenderSettings {
  if (tier === 'software') {
    return { antialias: false, maxPixelRatio: 1, boneCellSizes: [0, 0.003, 0.006], boneMaxCellPixels: 2.5, skinSheen: false };
  }
  return { antialias: true, maxPixelRatio: 2, boneCellSizes: [0], boneMaxCellPixels: 0, skinSheen: true };
}
