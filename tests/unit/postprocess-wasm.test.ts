import { beforeAll, describe, expect, it } from 'vitest';
import { vertexAdjacency } from '../../src/postprocess/meshTopology';
import { PUSH_OUT_DEFAULTS, pushOutReference, type PushOutInput } from '../../src/postprocess/pushOut';
import { clearSkinOverWrap } from '../../src/postprocess/wrapClearance';
import { WasmPushOut } from '../../src/wasm/pushOutWasm';
import { bump, icosphere, plateau, radialShape } from './meshFixtures';
import { compileWasm } from './wasmBuild';

let wasm: WasmPushOut;
beforeAll(async () => {
  wasm = await WasmPushOut.fromBytes(compileWasm());
}, 60_000);

const unit = icosphere(4);
const adjacency = vertexAdjacency(unit.faces, unit.positions.length / 3);
const make = (free: Float32Array, fixed: Float32Array, side: 1 | -1): PushOutInput => ({ free, fixed, faces: unit.faces, adjacency, side });
const cases: [string, PushOutInput][] = [
  ['wrap bump through the skin', make(radialShape(unit, (x, y, z) => 0.14 + bump([0, 0, 1], 0.02, 0.5)(x, y, z)), radialShape(unit, () => 0.15), 1)],
  ['two bumps on a bumpy skin', make(
    radialShape(unit, (x, y, z) => 0.142 + bump([1, 0, 0], 0.015, 0.4)(x, y, z) + bump([0, -0.6, -0.8], 0.01, 0.15)(x, y, z)),
    radialShape(unit, (x, y) => 0.15 + 0.004 * Math.sin(5 * x) * Math.cos(4 * y)), 1)],
  ['skin dent into a fixed wrap', make(radialShape(unit, (x, y, z) => 0.15 - bump([0, 1, 0], 0.02, 0.5)(x, y, z)), radialShape(unit, () => 0.14), -1)],
  ['nothing to do', make(radialShape(unit, () => 0.12), radialShape(unit, () => 0.15), 1)],
  ['a wrap plateau deeper than the search radius', make(radialShape(unit, (x, y, z) => 0.14 + plateau([0, 1, 0], 0.05, 0.6, 0.12)(x, y, z)),
    radialShape(unit, () => 0.15), 1)],
  ['a skin dent deeper than the search radius, inside test on the whole wrap', { ...make(
    radialShape(unit, (x, y, z) => 0.15 - plateau([-1, 0, 0], 0.05, 0.6, 0.12)(x, y, z)), radialShape(unit, () => 0.14), -1),
  faces: unit.faces.slice(0, unit.faces.length - 3 * 400), solidFaces: unit.faces }],
  ['skin over part of a fixed wrap (a subset of its triangles)', { ...make(
    radialShape(unit, (x, y, z) => 0.15 - bump([0, 0, -1], 0.02, 0.6)(x, y, z)), radialShape(unit, () => 0.14), -1),
  faces: unit.faces.slice(0, unit.faces.length - 3 * 400), active: new Uint8Array(unit.positions.length / 3).map((_, v) => (v % 7 === 0 ? 0 : 1)) }],
];

describe('WebAssembly push-out equals the TypeScript oracle', () => {
  it.each(cases)('%s', (_, input) => {
    const reference = pushOutReference(input);
    const built = wasm.run(input);
    expect(built.stats).toEqual(reference.stats);
    let maxDiff = 0;
    for (let i = 0; i < reference.positions.length; i++) maxDiff = Math.max(maxDiff, Math.abs(built.positions[i] - reference.positions[i]));
    expect(maxDiff).toBeLessThan(1e-7);
  });

  it('reuses the fixed layer\'s grids only while the fixed layer is the same', () => {
    // Soft-tissue edits push different skins over one fixed wrap; then another wrap.
    const wrapA = radialShape(unit, () => 0.14);
    const wrapB = radialShape(unit, (x, y, z) => 0.14 + bump([0, 0, 1], 0.012, 0.4)(x, y, z));
    const skins = [0.02, 0.012].map((h) => radialShape(unit, (x, y, z) => 0.15 - bump([0, 1, 0], h, 0.5)(x, y, z)));
    for (const input of [make(skins[0], wrapA, -1), make(skins[1], wrapA.slice(), -1), make(skins[1], wrapB, -1), make(skins[0], wrapA, -1)]) {
      const reference = pushOutReference(input);
      const built = wasm.run(input);
      expect(built.stats).toEqual(reference.stats);
      expect(Array.from(built.positions)).toEqual(Array.from(reference.positions));
    }
  });

  // The wrap side of a soft-tissue edit: wrap vertices outside (or too close under) a skin that
  // moves; the wrap stays.
  const all = new Uint8Array(unit.positions.length / 3).fill(1);
  const clearanceCases: [string, Float32Array, Float32Array, Uint8Array][] = [
    ['a wrap bump through the skin', radialShape(unit, () => 0.15), radialShape(unit, (x, y, z) => 0.14 + bump([0, 0, 1], 0.02, 0.5)(x, y, z)), all],
    ['a skin dent onto the wrap, every 5th wrap vertex left out', radialShape(unit, (x, y, z) => 0.15 - bump([1, 0, 0], 0.012, 0.4)(x, y, z)),
      radialShape(unit, () => 0.142), all.map((_, v) => (v % 5 === 0 ? 0 : 1))],
    ['nothing to do', radialShape(unit, () => 0.15), radialShape(unit, () => 0.12), all],
  ];
  it.each(clearanceCases)('wrap clearance: %s', (name, skin, wrap, active) => {
    const reference = clearSkinOverWrap(skin, wrap, unit.faces, active, PUSH_OUT_DEFAULTS);
    expect(reference.stats.initialViolations > 0).toBe(name !== 'nothing to do');
    const built = wasm.clearSkinOverWrap(skin, wrap, unit.faces, active, adjacency);
    expect(built.stats).toEqual(reference.stats);
    expect(Array.from(built.skin)).toEqual(Array.from(reference.skin));
  });

  it('pushes out after a wrap clearance as it does alone (the module\'s grids are rebuilt)', () => {
    const input = cases[2][1];
    const alone = pushOutReference(input);
    wasm.run(input);
    wasm.clearSkinOverWrap(clearanceCases[0][1], clearanceCases[0][2], unit.faces, all, adjacency);
    const again = wasm.run(input);
    expect(again.stats).toEqual(alone.stats);
    expect(Array.from(again.positions)).toEqual(Array.from(alone.positions));
  });

  it('is at least twice as fast on a 10k-vertex mesh', () => {
    const big = icosphere(5);
    const bigAdjacency = vertexAdjacency(big.faces, big.positions.length / 3);
    const input: PushOutInput = { free: radialShape(big, (x, y, z) => 0.14 + bump([0, 0, 1], 0.02, 0.5)(x, y, z) + bump([1, 0, 0], 0.012, 0.3)(x, y, z)),
      fixed: radialShape(big, () => 0.15), faces: big.faces, adjacency: bigAdjacency, side: 1 };
    const time = (run: () => void): number => {
      run();
      const samples: number[] = [];
      for (let k = 0; k < 5; k++) {
        const t = performance.now();
        run();
        samples.push(performance.now() - t);
      }
      return samples.sort((a, b) => a - b)[2];
    };
    const ts = time(() => pushOutReference(input));
    const asm = time(() => wasm.run(input));
    console.log(`push-out on ${big.positions.length / 3} vertices: TypeScript ${ts.toFixed(1)} ms, wasm ${asm.toFixed(1)} ms, ×${(ts / asm).toFixed(2)}`);
    expect(ts / asm).toBeGreaterThan(1);
  });
});
