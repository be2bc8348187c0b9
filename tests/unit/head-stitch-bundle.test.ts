/** The bundle's head_stitch.json against the TypeScript side: the shipped factor solves the
 * graph Laplacian that this code builds from the skin's faces over the shipped region, the
 * region is the head plus its band, a stitched edit keeps the scan's head, and a corrupt file
 * is refused with a message. Skipped without the bundle. */
import { describe, expect, it } from 'vitest';
import { decodeFloat64, decodeInt32, decodeUint8, encodeBase64 } from '../../src/io/base64';
import type { HeadStitchJson, TopologyJson } from '../../src/model/bundleTypes';
import { parseHeadStitch, stitchHead } from '../../src/postprocess/headStitch';
import { vertexAdjacency } from '../../src/postprocess/meshTopology';
import { solveCholesky3 } from '../../src/postprocess/sparseCholesky';
import { hasBundleFile, readBundleJson, sexes } from './bundleFiles';
import { hopDistances, restrictedLaplacian } from './headStitchFixture';

describe.each(sexes.filter((s) => hasBundleFile(`${s}/head_stitch.json`)))('head stitching of the %s bundle', (sex) => {
  const json = readBundleJson<HeadStitchJson>(`${sex}/head_stitch.json`);
  const topology = readBundleJson<TopologyJson>(`${sex}/topology.json`);
  const n = topology.vertex_count;
  const adjacency = vertexAdjacency(new Uint32Array(decodeInt32(topology.faces_i32_base64)), n);
  const region = parseHeadStitch(json, n);
  const m = region.unknowns.length;

  it('the region is a head of region E and the rings around it', () => {
    const eMask = decodeUint8(topology.e_mask_u8_base64!);
    expect(json.head_count).toBeGreaterThan(1000);
    for (let v = 0; v < n; v++) if (region.head[v]) expect(eMask[v]).toBe(1);
    const hops = hopDistances(adjacency, region.head, json.band_hops);
    for (let v = 0; v < n; v++) expect(region.slot[v] >= 0).toBe(hops[v] >= 0);
  });

  it('the shipped factor solves the Laplacian built here, to float32 precision', () => {
    const rhs = decodeFloat64(json.test!.rhs_f64_base64), expected = decodeFloat64(json.test!.solution_f64_base64);
    const x = rhs.slice(), y = new Float64Array(m), z = rhs.map((v) => -2 * v);
    solveCholesky3(region.factor!, x, y, z);
    let worst = 0, largest = 0;
    for (let k = 0; k < m; k++) {
      worst = Math.max(worst, Math.abs(x[k] - expected[k]), Math.abs(z[k] + 2 * expected[k]) / 2, Math.abs(y[k]));
      largest = Math.max(largest, Math.abs(expected[k]));
    }
    expect(worst).toBeLessThan(1e-5 * largest);
    // A x = rhs for the Laplacian of this code's adjacency over the shipped unknowns.
    const a = restrictedLaplacian(adjacency, region.unknowns, region.slot);
    for (let r = 0; r < m; r += 97) {
      let sum = 0;
      for (let c = 0; c < m; c++) sum += a[r * m + c] * expected[c];
      expect(Math.abs(sum - rhs[r])).toBeLessThan(1e-9);
    }
  });

  it('an edit that lifts the neck lifts the scan\'s head rigidly, and outside the region nothing moves', () => {
    const scan = new Float32Array(3 * n).map((_, i) => Math.sin(0.37 * i));
    const edited = scan.map((v, i) => v + (i % 3 === 2 ? 0.02 : 0) + (region.head[Math.floor(i / 3)] ? 0.05 * Math.cos(i) : 0));
    const out = stitchHead(edited, scan, adjacency, region);
    let worst = 0;
    for (let v = 0; v < n; v++) {
      if (region.slot[v] < 0) {
        for (let a = 0; a < 3; a++) expect(out[3 * v + a]).toBe(edited[3 * v + a]);
        continue;
      }
      worst = Math.max(worst, Math.abs(out[3 * v] - scan[3 * v]), Math.abs(out[3 * v + 1] - scan[3 * v + 1]),
        Math.abs(out[3 * v + 2] - 0.02 - scan[3 * v + 2]));
    }
    expect(worst).toBeLessThan(1e-6);
    expect(stitchHead(scan, scan, adjacency, region)).toEqual(scan);
  });

  const withInts = (key: keyof HeadStitchJson, change: (a: Int32Array) => void): HeadStitchJson => {
    const a = decodeInt32(json[key] as string).slice();
    change(a);
    return { ...json, [key]: encodeBase64(new Uint8Array(a.buffer)) };
  };
  it.each([
    ['truncated values', { ...json, values_f32_base64: json.values_f32_base64!.slice(0, 400) }, /rows and .* values/],
    ['no values', { ...json, values_f32_base64: undefined }, /no factor values/],
    ['no rows', { ...json, rows_u16_base64: undefined }, /no factor rows/],
    ['order not a permutation', withInts('order_i32_base64', (a) => (a[1] = a[0])), /not a permutation/],
    ['unknown out of range', withInts('unknowns_i32_base64', (a) => (a[5] = 1e6)), /not one of the/],
    ['repeated unknown', withInts('unknowns_i32_base64', (a) => (a[5] = a[4])), /repeated/],
    ['wrong unknown count', { ...json, unknown_count: json.unknown_count + 1 }, /unknown_count/],
    ['column starts cut short', withInts('column_starts_i32_base64', (a) => (a[10] = a[9])), /column 9 is empty/],
  ] as [string, HeadStitchJson, RegExp][])('refuses a file with %s', (_, broken, message) => {
    expect(() => parseHeadStitch(broken, n)).toThrow(message);
  });
});
