/** The bench's software-render figures: how long an edit takes to reach the screen when WebGL
 * is software (SwiftShader in the bench's headless Chromium), in two views:
 *   participant  the skin alone, opaque (no bones, no wrap): what a participant of a study sees
 *   layered      the default view: the translucent skin over the bones
 * Each edit starts from a quiet page (the previous body settled, its bones warped, every frame
 * drawn) and is timed from the store edit to the end of the first frame that shows it: the
 * frame's requestAnimationFrame turn, then a 1-pixel readPixels, which returns only once the
 * GPU process has drawn every command before it. */
import { percentile } from './bench-page.mjs';

/** The two views, set through the page's own toolbar. */
const VIEWS = {
  participant: { bones: false, wrap: false, opacity: 1 },
  layered: { bones: true, wrap: false, opacity: 0.75 },
};

export const renderTargets = {
  software_render_participant_ms_p50: ['≤ 100', (v) => v <= 100],
  software_render_participant_ms_p90: ['', null],
  software_render_layered_ms_p50: ['≤ 200', (v) => v <= 200],
  software_render_layered_ms_p90: ['', null],
};

async function setView(page, { bones, wrap, opacity }) {
  await page.evaluate(({ bones, wrap, opacity }) => {
    const check = (selector, on) => {
      const box = document.querySelector(selector);
      if (box.checked !== on) {
        box.checked = on;
        box.dispatchEvent(new Event('change', { bubbles: true }));
      }
    };
    check('#show-bones', bones);
    check('#show-wrap', wrap);
    const slider = document.querySelector('#opacity');
    slider.value = String(opacity);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  }, { bones, wrap, opacity });
}

/** `edits` timed edits per view after 5 untimed ones; each moves an arm length and a soft-tissue
 * latent, so both decoder parts run, as in the decode sweeps. */
async function timeView(page, edits) {
  return page.evaluate(async ({ edits }) => {
    const hook = window.__tailorme;
    const canvas = document.querySelector('#viewport canvas');
    const gl = canvas.getContext('webgl2') ?? canvas.getContext('webgl');
    const pixel = new Uint8Array(4);
    const nextFrame = () => new Promise((resolve) => requestAnimationFrame(() => resolve()));
    const drawn = () => gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    const frameDone = async () => {
      await nextFrame();
      drawn();
    };
    const mean = hook.meanCode();
    const out = { ms: [], buffersMs: [], turnMs: [], framesPerEdit: [] };
    for (let i = 0; i < edits + 5; i++) {
      await hook.whenIdle();
      await frameDone();
      await frameDone();
      const code = mean.slice();
      code[49] = mean[49] + Math.sin(i / 3) * 1.5;
      code[60] = mean[60] + Math.cos(i / 2);
      const frames = hook.info().framesRendered;
      const started = performance.now();
      await hook.timeDecode(code);
      const inBuffers = performance.now();
      // The view asked for its frame before the layers were reported drawn, so its
      // requestAnimationFrame callback runs before this one, in the same turn.
      await nextFrame();
      const turnEnded = performance.now();
      drawn();
      const ms = performance.now() - started;
      if (hook.info().framesRendered === frames) throw new Error('render bench: no frame was drawn after an edit');
      await hook.whenIdle();
      await frameDone();
      if (i >= 5) {
        out.ms.push(ms);
        out.buffersMs.push(inBuffers - started);
        out.turnMs.push(turnEnded - inBuffers);
        out.framesPerEdit.push(hook.info().framesRendered - frames);
      }
    }
    // The same view drawn again with nothing else running (the front view button asks for a
    // frame): the frame's own cost, apart from the decode and the workers' settling.
    out.frameOnlyMs = [];
    const front = document.querySelector('[data-view="front"]');
    for (let i = 0; i < 15; i++) {
      await frameDone();
      const started = performance.now();
      front.click();
      await frameDone();
      out.frameOnlyMs.push(performance.now() - started);
    }
    return out;
  }, { edits });
}

/** What the page's WebGL runs on, as the view's renderer reports it. */
async function rendererInfo(page) {
  return page.evaluate(() => {
    const canvas = document.querySelector('#viewport canvas');
    const gl = canvas.getContext('webgl2') ?? canvas.getContext('webgl');
    const debug = gl.getExtension('WEBGL_debug_renderer_info');
    const attributes = gl.getContextAttributes();
    return {
      renderer: debug ? gl.getParameter(debug.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
      drawingBuffer: `${gl.drawingBufferWidth}×${gl.drawingBufferHeight} px`,
      canvas: `${canvas.clientWidth}×${canvas.clientHeight} css px`,
      antialias: attributes.antialias,
    };
  });
}

/** Runs both views on a page showing a body, then restores the page's default view. */
export async function benchRender(page, { edits = 30, notes }) {
  const results = {};
  const info = await rendererInfo(page);
  for (const [name, view] of Object.entries(VIEWS)) {
    await setView(page, view);
    const { ms, buffersMs, turnMs, framesPerEdit, frameOnlyMs } = await timeView(page, edits);
    results[`software_render_${name}_frame_only_ms_p50`] = +percentile(frameOnlyMs, 50).toFixed(1);
    results[`software_render_${name}_ms_p50`] = +percentile(ms, 50).toFixed(1);
    results[`software_render_${name}_ms_p90`] = +percentile(ms, 90).toFixed(1);
    // Where it goes: the edit to its layers in the buffers (decode, hops), from there to the
    // end of the frame's turn (waiting for it, three's draw calls and uploads), and the
    // software rasterizer finishing the frame.
    results[`software_render_${name}_to_buffers_ms_p50`] = +percentile(buffersMs, 50).toFixed(1);
    results[`software_render_${name}_frame_turn_ms_p50`] = +percentile(turnMs, 50).toFixed(1);
    results[`software_render_${name}_raster_ms_p50`] = +percentile(ms.map((m, i) => m - buffersMs[i] - turnMs[i]), 50).toFixed(1);
    results[`software_render_${name}_frames_per_edit_p50`] = percentile(framesPerEdit, 50);
  }
  await setView(page, VIEWS.layered);
  results.software_render_edits = edits;
  results.software_render_webgl = info;
  notes.push(`software render: edit → first frame showing it, drawn (rAF turn + 1-pixel readPixels), from a quiet page, ${edits} edits per view; `
    + `${info.renderer}, drawing buffer ${info.drawingBuffer} (${info.canvas}), antialias ${info.antialias}; `
    + `participant ${results.software_render_participant_ms_p50} ms p50 / ${results.software_render_participant_ms_p90} ms p90, `
    + `layered ${results.software_render_layered_ms_p50} / ${results.software_render_layered_ms_p90} ms; frames per edit until settled `
    + `${results.software_render_participant_frames_per_edit_p50} / ${results.software_render_layered_frames_per_edit_p50}`);
  return results;
}
