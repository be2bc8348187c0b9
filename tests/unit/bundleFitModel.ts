/** The scan fit's graphs of the committed bundle in onnxruntime-web under node, set up as the
 * scan worker sets them up (start step included when model.json names it). */
import { readFileSync } from 'node:fs';
import * as ort from 'onnxruntime-web/wasm';
import type { ModelInfo, Sex } from '../../src/model/bundleTypes';
import { OrtFitModel, startStepCount } from '../../src/fit/fitModel';
import { LatentUnits } from '../../src/fit/latentUnits';
import { decoderPartFeed } from '../../src/model/decoderParts';
import { bundlePath } from './bundleFiles';

export const FIT_GRAPHS = ['model.json', 'fit.onnx', 'skin_encoder.onnx', 'decoder.onnx'];

export async function bundleFitModel(sex: Sex): Promise<{ model: OrtFitModel; info: ModelInfo }> {
  ort.env.wasm.numThreads = 1;
  ort.env.wasm.wasmBinary = readFileSync('node_modules/onnxruntime-web/dist/ort-wasm-simd-threaded.wasm');
  const info: ModelInfo = JSON.parse(readFileSync(bundlePath(`${sex}/model.json`), 'utf8'));
  const session = (file: string) => ort.InferenceSession.create(readFileSync(bundlePath(`${sex}/${file}`)),
    { executionProviders: ['wasm'], logSeverityLevel: 3 });
  const steps = startStepCount(info, `${sex}/model.json`);
  const startStep = steps > 0 ? { session: await session(info.files.start_step ?? 'start_step.onnx'), steps } : undefined;
  const model = new OrtFitModel(ort.Tensor, {
    encoder: await session('skin_encoder.onnx'), fit: await session('fit.onnx'), decoder: await session('decoder.onnx'),
    decoderPart: decoderPartFeed(info.decoder, 'both', `${sex}/model.json`), startStep,
  }, info.vertex_count, info.mean_code.length, LatentUnits.fromLatents(info.latents));
  return { model, info };
}
