import { beforeAll, describe, expect, it } from 'vitest';
import { vertexAdjacency } from '../../src/postprocess/meshTopology';
import { PUSH_OUT_DEFAULTS, pushOutReference, type PushOutInput } from '../../src/postprocess/pushOut';
import { clearSkinOverWrap, SPREAD_RINGS, spreadFactor, spreadMoves } from '../../src/postprocess/wrapClearance';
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
  const shifted = (positions: Float32Array, by: [number, number, number]): Float32Array => positions.map((p, i) => p + by[i % 3]);
  const clearanceCases: [string, Float32Array, Float32Array, Uint8Array][] = [
    ['a wrap bump through the skin', radialShape(unit, () => 0.15), radialShape(unit, (x, y, z) => 0.14 + bump([0, 0, 1], 0.02, 0.5)(x, y, z)), all],
    ['a skin dent onto the wrap, every 5th wrap vertex left out', radialShape(unit, (x, y, z) => 0.15 - bump([1, 0, 0], 0.012, 0.4)(x, y, z)),
      radialShape(unit, () => 0.142), all.map((_, v) => (v % 5 === 0 ? 0 : 1))],
    ['nothing to do', radialShape(unit, () => 0.15), radialShape(unit, () => 0.12), all],
    ['a wrap shifted 1.5 cm out of the skin', radialShape(unit, () => 0.15), shifted(radialShape(unit, () => 0.12), [0.045, 0, 0]), all],
  ];
  it.each(clearanceCases)('wrap clearance: %s', (name, skin, wrap, active) => {
    const reference = clearSkinOverWrap(skin, wrap, unit.faces, active, adjacency, PUSH_OUT_DEFAULTS);
    expect(reference.stats.initialViolations > 0).toBe(name !== 'nothing to do');
    const built = wasm.clearSkinOverWrap(skin, wrap, unit.faces, active, adjacency);
    expect(built.stats).toEqual(reference.stats);
    expect(Array.from(built.skin)).toEqual(Array.from(reference.skin));
  });

  it('clears a wrap 1.5 cm out of the skin', () => {
    const [, skin, wrap] = clearanceCases[3];
    const { stats } = clearSkinOverWrap(skin, wrap, unit.faces, all, adjacency, PUSH_OUT_DEFAULTS);
    expect(stats.initialViolations).toBeGreaterThan(20);
    expect(stats.outside).toBe(0);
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

  // The speedup is a bench figure (wasm_vs_ts_speedup), not a test: here the times are only logged.
  it('equals the oracle on a 10k-vertex mesh', () => {
    const big = icosphere(5);
    const bigAdjacency = vertexAdjacency(big.faces, big.positions.length / 3);
    const input: PushOutInput = { free: radialShape(big, (x, y, z) => 0.14 + bump([0, 0, 1], 0.02, 0.5)(x, y, z) + bump([1, 0, 0], 0.012, 0.3)(x, y, z)),
      fixed: radialShape(big, () => 0.15), faces: big.faces, adjacency: bigAdjacency, side: 1 };
    const timed = <T>(run: () => T): { ms: number; result: T } => {
      const t = performance.now();
      const result = run();
      return { ms: performance.now() - t, result };
    };
    const ts = timed(() => pushOutReference(input));
    const asm = timed(() => wasm.run(input));
    console.log(`push-out on ${big.positions.length / 3} vertices, one cold run each: TypeScript ${ts.ms.toFixed(1)} ms, wasm ${asm.ms.toFixed(1)} ms`);
    expect(asm.result.stats).toEqual(ts.result.stats);
    expect(ts.result.stats.initialViolations).toBeGreaterThan(0);
    let maxDiff = 0;
    for (let i = 0; i < ts.result.positions.length; i++) maxDiff = Math.max(maxDiff, Math.abs(asm.result.positions[i] - ts.result.positions[i]));
    expect(maxDiff).toBeLessThan(1e-7);
  });
});

describe('the wrap clearance spreads each move over rings of the skin', () => {
  it('tapers a seed\'s move smoothly to zero along a path of vertices', () => {
    // A path 0 - 1 - ... - 9: ring r of seed 0 is vertex r.
    const n = 10;
    const offsets = Int32Array.from({ length: n + 1 }, (_, v) => (v === 0 ? 0 : 2 * v - 1));
    const neighbors = Int32Array.from(Array.from({ length: n }, (_, v) => [v - 1, v + 1].filter((u) => u >= 0 && u < n)).flat());
    const need = new Float64Array(n);
    const move = new Float64Array(3 * n);
    need[0] = 0.02;
    move[0] = 0.02;
    spreadMoves(need, move, { vertexCount: n, offsets, neighbors }, new Int32Array(n));
    const shares = Array.from({ length: n }, (_, v) => move[3 * v] / 0.02);
    let weight = 1;
    for (let r = 1; r <= SPREAD_RINGS; r++) {
      weight *= spreadFactor(r, SPREAD_RINGS);
      expect(shares[r]).toBeCloseTo(weight, 12);
      expect(shares[r]).toBeLessThan(shares[r - 1]);
    }
    expect(shares[SPREAD_RINGS + 1]).toBe(0);
    expect(need[SPREAD_RINGS + 1]).toBe(0);
    expect(shares[1]).toBeGreaterThan(0.9); // smoothstep: flat near the seed, flat near zero
    expect(shares[SPREAD_RINGS]).toBeLessThan(0.1);
  });
});

