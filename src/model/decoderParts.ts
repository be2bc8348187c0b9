/** decoder.onnx's parts (training/export/decoder_graph.py): one graph whose `part` input picks
 * what it decodes: both layers (skin rows, then the full wrap), the skin alone, or the wrap
 * alone, whose region-E rows then hold only their offset from the skin. The model worker runs
 * the skin and the wrap at once, in two sessions on two cores, and adds the skin's E rows to
 * the wrap as the graph does for both layers. Pure functions, node-testable. */
import { AssetError } from './assets';
import type { ModelInfo } from './bundleTypes';

export type DecoderPart = 'both' | 'skin' | 'wrap';

/** The input that selects a part, and its value (an int64 scalar). */
export interface DecoderPartFeed {
  input: string;
  value: BigInt64Array;
}

type DecoderInfo = ModelInfo['decoder'];

/** The feed for `part`; an AssetError for a bundle exported before the decoder had parts. */
export function decoderPartFeed(decoder: DecoderInfo, part: DecoderPart, file: string): DecoderPartFeed {
  const value = decoder.parts?.[part];
  if (!decoder.part_input || typeof value !== 'number') {
    throw new AssetError(file, `${file}: the decoder has no "${part}" part (a bundle exported before decoder parts; export it again)`);
  }
  return { input: decoder.part_input, value: BigInt64Array.of(BigInt(value)) };
}

/** The wrap part's rows made the full wrap, in place: the skin's rows added in region E. */
export function addSkinInRegionE(wrapRows: Float32Array, skin: Float32Array, regionE: Uint8Array): Float32Array {
  for (let v = 0; v < regionE.length; v++) {
    if (!regionE[v]) continue;
    wrapRows[3 * v] += skin[3 * v];
    wrapRows[3 * v + 1] += skin[3 * v + 1];
    wrapRows[3 * v + 2] += skin[3 * v + 2];
  }
  return wrapRows;
}

/** The code entries the wrap part reads (model.json decoder.wrap_reads): the skeleton group's,
 * or every entry. An edit that leaves them as they were leaves the wrap as it was. */
export function wrapCodeEntries(info: ModelInfo): Uint32Array {
  const all = info.latents.map((latent) => latent.index);
  const read = info.decoder.wrap_reads === 'skeleton group'
    ? info.latents.filter((latent) => latent.group === 'skeleton').map((latent) => latent.index) : all;
  return Uint32Array.from(read);
}

/** Whether codes a and b agree at every one of `entries`. */
export function sameAt(a: Float32Array, b: Float32Array, entries: Uint32Array): boolean {
  for (const i of entries) if (a[i] !== b[i]) return false;
  return true;
}
