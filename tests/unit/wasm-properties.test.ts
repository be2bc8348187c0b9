/** Properties of the WebAssembly kernels against their TypeScript oracles, on small generated
 * meshes and hostile variations of them: for any input both refuse it with the same
 * CollisionInputError, or both run and agree; the module never traps on an input the checks let
 * through, and a trap forced through the raw exports never sticks to the next body. */
import fc from 'fast-check';
import { seededUniform } from '../../src/model/latentSpace';
import { beforeAll, describe, expect, it } from 'vitest';
import { warpPointsReference, type RbfSystem } from '../../src/geometry/rbf';
import { CollisionInputError, gridProblem, MAX_GRID_ENTRIES } from '../../src/postprocess/collisionInput';
import { vertexAdjacency, type VertexAdjacency } from '../../src/postprocess/meshTopology';
import { PUSH_OUT_DEFAULTS, pushOutReference, type PushOutInput } from '../../src/postprocess/pushOut';
import { clearSkinOverWrap } from '../../src/postprocess/wrapClearance';
import { WasmKernelError } from '../../src/wasm/instantiate';
import { WasmPushOut } from '../../src/wasm/pushOutWasm';
import { WasmRbfWarp } from '../../src/wasm/rbfWarpWasm';
import { bump, icosphere, radialShape, type TestMesh } from './meshFixtures';
import { compileWasm } from './wasmBuild';

const RUNS = { seed: 42, numRuns: 80 };

let pushOut: WasmPushOut;
let warp: WasmRbfWarp;
beforeAll(async () => {
  const bytes = compileWasm();
  [pushOut, warp] = await Promise.all([WasmPushOut.fromBytes(bytes), WasmRbfWarp.fromBytes(bytes)]);
}, 60_000);

const seeded = seededUniform;

type Outcome<T> = { ok: true; value: T } | { ok: false; error: unknown };

function outcome<T>(run: () => T): Outcome<T> {
  try {
    return { ok: true, value: run() };
  } catch (error) {
    return { ok: false, error };
  }
}

const describeError = (error: unknown): string => (error instanceof Error ? `${error.name}: ${error.message}` : String(error));

/** Both refused with the same CollisionInputError, or both ran: then true (compare the values). */
function sameVerdict<T>(reference: Outcome<T>, built: Outcome<T>): boolean {
  const verdicts = [reference, built].map((o) => (o.ok ? 'ran' : describeError(o.error)));
  expect(verdicts[1]).toBe(verdicts[0]);
  if (!reference.ok) {
    expect(reference.error).toBeInstanceOf(CollisionInputError);
    expect(!built.ok && built.error).toBeInstanceOf(CollisionInputError);
    return false;
  }
  return true;
}

/** Element by element within `tolerance` (relative past 1 m); NaN only where the other is NaN. */
function expectClose(built: Float32Array, reference: Float32Array, tolerance: number): void {
  expect(built.length).toBe(reference.length);
  for (let i = 0; i < reference.length; i++) {
    const a = built[i], b = reference[i];
    if (Object.is(a, b)) continue;
    if (Math.abs(a - b) <= tolerance * Math.max(1, Math.abs(b))) continue;
    expect.fail(`entry ${i}: wasm ${a}, TypeScript ${b}`);
  }
}

// Small closed meshes: the fixed surface and a free layer near it, both on one triangulation.
const meshes: (TestMesh & { adjacency: VertexAdjacency })[] = [1, 2].map((s) => {
  const mesh = icosphere(s);
  return { ...mesh, adjacency: vertexAdjacency(mesh.faces, mesh.positions.length / 3) };
});

const base = fc.record({
  mesh: fc.constantFrom(0, 1),
  radius: fc.double({ min: 0.03, max: 0.4, noNaN: true }),
  gap: fc.double({ min: -0.03, max: 0.03, noNaN: true }),
  bumpHeight: fc.double({ min: -0.04, max: 0.04, noNaN: true }),
  noise: fc.double({ min: 0, max: 0.01, noNaN: true }),
  seed: fc.integer(),
  side: fc.constantFrom<1 | -1>(1, -1),
  /** 1e-5 puts the whole body inside one grid cell; 12 makes it up to 9.6 m across, 30 up to 24 m. */
  scale: fc.constantFrom(1, 1, 1, 1e-5, 0.02, 12, 30),
  shift: fc.tuple(fc.double({ min: -3, max: 3, noNaN: true }), fc.double({ min: -3, max: 3, noNaN: true }), fc.double({ min: -3, max: 3, noNaN: true })),
  active: fc.constantFrom('all', 'none', 'some', 'default'),
});

const hostileValue = fc.constantFrom(NaN, Infinity, -Infinity, 1e308, 3.4e38, -1e6, 1e6, 150, 1e-30, 0);
const mutation = fc.oneof(
  { arbitrary: fc.constant({ kind: 'none' as const }), weight: 4 },
  fc.record({ kind: fc.constant('degenerateFace' as const), face: fc.nat(), how: fc.constantFrom(0, 1, 2) }),
  fc.record({ kind: fc.constant('coincident' as const), a: fc.nat(), b: fc.nat(), layers: fc.constantFrom(0, 1, 2) }),
  fc.record({ kind: fc.constant('value' as const), free: fc.boolean(), index: fc.nat(), value: hostileValue }),
  fc.record({ kind: fc.constant('faceIndex' as const), index: fc.nat(), past: fc.constantFrom(0, 1, 99_999, 2 ** 32 - 1) }),
  fc.record({ kind: fc.constant('neighbor' as const), index: fc.nat(), value: fc.constantFrom(-1, 0, 1, 10_000) }),
  fc.record({ kind: fc.constant('length' as const), what: fc.constantFrom('free', 'fixed', 'active', 'faces', 'offsets', 'vertexCount') }),
  fc.record({ kind: fc.constant('noFaces' as const), solid: fc.boolean() }),
  fc.record({ kind: fc.constant('soup' as const), count: fc.integer({ min: 1, max: 40 }), span: fc.integer({ min: 3, max: 200 }), seed: fc.integer() }),
  fc.record({ kind: fc.constant('collapse' as const), free: fc.boolean() }),
  fc.record({ kind: fc.constant('shuffle' as const), seed: fc.integer() }),
);

type BaseCase = typeof base extends fc.Arbitrary<infer T> ? T : never;
type Mutation = typeof mutation extends fc.Arbitrary<infer T> ? T : never;

/** A push-out input from a generated case; `faces` may be a subset of `solidFaces`. */
function buildInput(c: BaseCase, m: Mutation): PushOutInput {
  const mesh = meshes[c.mesh];
  const n = mesh.positions.length / 3;
  const random = seeded(c.seed);
  const jitter = new Float64Array(n).map(() => c.noise * (random() - 0.5));
  let v = 0;
  const fixedRadius = (): number => c.radius + jitter[v++ % n];
  const place = (positions: Float32Array): Float32Array => positions.map((p, i) => c.scale * (p + c.shift[i % 3]));
  const fixed = place(radialShape(mesh, fixedRadius));
  v = 0;
  const free = place(radialShape(mesh, (x, y, z) => c.radius + c.gap + jitter[v++ % n] + bump([0, 0, 1], c.bumpHeight, 0.6)(x, y, z)));
  const active = c.active === 'default' ? undefined
    : new Uint8Array(n).map((_, i) => (c.active === 'all' ? 1 : c.active === 'none' ? 0 : (i * 7 + c.seed) % 3 === 0 ? 0 : 1));
  const input: PushOutInput = { free, fixed, faces: mesh.faces, adjacency: mesh.adjacency, side: c.side, active };
  const pick = (index: number, length: number): number => index % length;
  switch (m.kind) {
    case 'none':
      break;
    case 'degenerateFace': {
      const faces = mesh.faces.slice();
      const f = pick(m.face, faces.length / 3);
      if (m.how === 0) faces[3 * f + 1] = faces[3 * f];
      else if (m.how === 1) faces[3 * f + 1] = faces[3 * f + 2] = faces[3 * f];
      else {
        // Three distinct but collinear points.
        const [a, b, c2] = [faces[3 * f], faces[3 * f + 1], faces[3 * f + 2]];
        for (let k = 0; k < 3; k++) fixed[3 * c2 + k] = 2 * fixed[3 * b + k] - fixed[3 * a + k];
      }
      input.faces = faces;
      break;
    }
    case 'coincident': {
      const a = pick(m.a, n), b = pick(m.b, n);
      for (const layer of m.layers === 0 ? [fixed] : m.layers === 1 ? [free] : [fixed, free]) {
        for (let k = 0; k < 3; k++) layer[3 * b + k] = layer[3 * a + k];
      }
      break;
    }
    case 'value':
      (m.free ? free : fixed)[pick(m.index, 3 * n)] = m.value;
      break;
    case 'faceIndex': {
      const faces = mesh.faces.slice();
      faces[pick(m.index, faces.length)] = Math.min(2 ** 32 - 1, n + m.past);
      input.faces = faces;
      break;
    }
    case 'neighbor': {
      const neighbors = mesh.adjacency.neighbors.slice();
      neighbors[pick(m.index, neighbors.length)] = m.value === 10_000 ? n : m.value;
      input.adjacency = { ...mesh.adjacency, neighbors };
      break;
    }
    case 'length':
      if (m.what === 'free') input.free = free.slice(0, free.length - 3);
      else if (m.what === 'fixed') input.fixed = fixed.slice(0, fixed.length - 1);
      else if (m.what === 'active') input.active = new Uint8Array(n + 1).fill(1);
      else if (m.what === 'faces') input.faces = mesh.faces.slice(0, mesh.faces.length - 1);
      else if (m.what === 'offsets') input.adjacency = { ...mesh.adjacency, offsets: mesh.adjacency.offsets.slice(0, n) };
      else input.adjacency = { ...mesh.adjacency, vertexCount: n - 1 };
      break;
    case 'noFaces':
      if (m.solid) input.solidFaces = new Uint32Array(0);
      else {
        input.solidFaces = mesh.faces;
        input.faces = new Uint32Array(0);
      }
      break;
    case 'soup': {
      // A random triangle soup over the first `span` vertices, its adjacency its own.
      const soupRandom = seeded(m.seed);
      const span = Math.min(n, m.span);
      const faces = Uint32Array.from({ length: 3 * m.count }, () => Math.floor(soupRandom() * span));
      input.faces = faces;
      input.adjacency = vertexAdjacency(faces, n);
      break;
    }
    case 'collapse':
      // Every vertex of a layer on one point: every grid in one cell.
      (m.free ? free : fixed).set(Float32Array.from({ length: 3 * n }, (_, i) => c.scale * c.shift[i % 3]));
      break;
    case 'shuffle': {
      // The vertices out of the triangles' order, as in a scan read in another order.
      const shuffleRandom = seeded(m.seed);
      const order = Array.from({ length: n }, (_, i) => i).sort(() => shuffleRandom() - 0.5);
      input.free = Float32Array.from(order.flatMap((j) => [free[3 * j], free[3 * j + 1], free[3 * j + 2]]));
      input.fixed = Float32Array.from(order.flatMap((j) => [fixed[3 * j], fixed[3 * j + 1], fixed[3 * j + 2]]));
      break;
    }
  }
  return input;
}

describe('the WebAssembly push-out and its oracle give the same verdict', () => {
  it('on generated bodies and hostile variations of them', () => {
    fc.assert(fc.property(base, mutation, (c, m) => {
      const input = buildInput(c, m);
      const reference = outcome(() => pushOutReference(input));
      const built = outcome(() => pushOut.run(input));
      if (!sameVerdict(reference, built) || !reference.ok || !built.ok) return;
      expect(built.value.stats).toEqual(reference.value.stats);
      expectClose(built.value.positions, reference.value.positions, 1e-7);
    }), RUNS);
  });

  it('on the wrap clearance of generated bodies and hostile variations of them', () => {
    fc.assert(fc.property(base, mutation, (c, m) => {
      // Not on a triangle soup: the wrap drags its few triangles across an otherwise empty grid,
      // whose closest-point searches then sweep every cell, round after round (minutes in both
      // builds, not a fault). The push-out above runs on soups.
      fc.pre(m.kind !== 'soup');
      const input = buildInput(c, m);
      const active = input.active ?? new Uint8Array(input.free.length / 3).fill(1);
      // The skin is the fixed layer of the input, the wrap its free layer.
      const reference = outcome(() => clearSkinOverWrap(input.fixed, input.free, input.faces, active, input.adjacency, PUSH_OUT_DEFAULTS));
      const built = outcome(() => pushOut.clearSkinOverWrap(input.fixed, input.free, input.faces, active, input.adjacency));
      if (!sameVerdict(reference, built) || !reference.ok || !built.ok) return;
      expect(built.value.stats).toEqual(reference.value.stats);
      expectClose(built.value.skin, reference.value.skin, 0);
    }), RUNS);
  });
});

/** Two spheres on `mesh` with their vertices out of the triangles' order. */
function shuffled(mesh: TestMesh): PushOutInput {
  const n = mesh.positions.length / 3;
  const random = seeded(5);
  const order = Array.from({ length: n }, (_, i) => i).sort(() => random() - 0.5);
  const layer = (radius: number): Float32Array => {
    const sphere = radialShape(mesh, () => radius);
    return Float32Array.from(order.flatMap((j) => [sphere[3 * j], sphere[3 * j + 1], sphere[3 * j + 2]]));
  };
  return { free: layer(0.15), fixed: layer(0.14), faces: mesh.faces, adjacency: vertexAdjacency(mesh.faces, n), side: -1 };
}

describe('what the user reads when the collision step refuses a body', () => {
  const mesh = icosphere(3);
  const n = mesh.positions.length / 3;
  const adjacency = vertexAdjacency(mesh.faces, n);
  const skin = radialShape(mesh, () => 0.15);
  const wrap = radialShape(mesh, (x, y, z) => 0.14 + bump([0, 0, 1], 0.02, 0.5)(x, y, z));
  const body = (edit: Partial<PushOutInput>): PushOutInput => ({ free: skin, fixed: wrap, faces: mesh.faces, adjacency, side: -1, ...edit });
  const refusals: [string, PushOutInput, string | RegExp][] = [
    ['a body decoded from an absurd code', body({ free: skin.map((v) => v * 4.8e7), fixed: wrap.map((v) => v * 4.8e7) }),
      /^the body is [\d,]+ km across, beyond the 10 m the collision step handles$/],
    ['a body 150 m from the origin', body({ free: skin.map((v, i) => (i % 3 === 1 ? v + 150 : v)), fixed: wrap.map((v, i) => (i % 3 === 1 ? v + 150 : v)) }),
      /^the body lies 150\.\d m from the origin, beyond the 100 m the collision step handles$/],
    ['NaN in the skin', body({ free: skin.map((v, i) => (i === 37 ? NaN : v)) }), 'the body has non-finite coordinates (vertex 12 of the skin)'],
    ['a face past the vertices', body({ faces: mesh.faces.map((v, i) => (i === 10 ? 99_999 : v)) }), `face 3 names vertex 99,999 of ${n}`],
    ['layers of different lengths', body({ fixed: wrap.slice(3) }), `the skin has ${n} vertices and the wrap ${n - 1}: the two layers must match`],
    ['a scan whose vertices are out of order', shuffled(icosphere(4)),
      /^the body's triangles cross [\d,]+ cells of the collision grid, beyond the 4,194,304 it handles/],
  ];
  it.each(refusals)('%s', (_, input, message) => {
    for (const run of [() => pushOutReference(input), () => pushOut.run(input)]) {
      const result = outcome(run);
      expect(result.ok).toBe(false);
      if (result.ok) continue;
      expect(result.error).toBeInstanceOf(CollisionInputError);
      expect((result.error as Error).message).toMatch(message);
    }
    expect(MAX_GRID_ENTRIES).toBe(4_194_304);
  });

  it('stops the wrap clearance at the same round when the moved skin outgrows the grids', () => {
    // Inside-test cells just coarse enough for the skin's grids to fit; a wrap 1.5 cm out of
    // the skin then moves the skin out, and its grids no longer fit.
    const out = radialShape(mesh, () => 0.12).map((v, i) => v + (i % 3 === 0 ? 0.045 : 0));
    const all = new Uint8Array(n).fill(1);
    const fits = (cell: number): boolean => gridProblem(skin, mesh.faces, mesh.faces, { ...PUSH_OUT_DEFAULTS, containmentCellM: cell }) === null;
    let [lo, hi] = [1e-5, 1e-2];
    while (hi / lo > 1.001) {
      const mid = Math.sqrt(lo * hi);
      if (fits(mid)) hi = mid;
      else lo = mid;
    }
    const settings = { ...PUSH_OUT_DEFAULTS, containmentCellM: hi * 1.01 };
    const reference = outcome(() => clearSkinOverWrap(skin, out, mesh.faces, all, adjacency, settings));
    const built = outcome(() => pushOut.clearSkinOverWrap(skin, out, mesh.faces, all, adjacency, settings));
    expect(sameVerdict(reference, built)).toBe(false);
    expect(describeError(!built.ok && built.error)).toMatch(/moving the skin out over the wrap took it beyond what the collision step handles \(round \d+\)/);
    // The module declined without a trap: it still gives the oracle's answer.
    const near = radialShape(mesh, (x, y, z) => 0.14 + bump([0, 0, 1], 0.02, 0.5)(x, y, z));
    expect(pushOut.clearSkinOverWrap(skin, near, mesh.faces, all, adjacency)).toEqual(clearSkinOverWrap(skin, near, mesh.faces, all, adjacency, PUSH_OUT_DEFAULTS));
  });
});

describe('a fault in the module never sticks', () => {
  const mesh = icosphere(3);
  const n = mesh.positions.length / 3;
  const adjacency = vertexAdjacency(mesh.faces, n);
  const valid: PushOutInput = { free: radialShape(mesh, (x, y, z) => 0.15 - bump([0, 1, 0], 0.02, 0.5)(x, y, z)),
    fixed: radialShape(mesh, () => 0.14), faces: mesh.faces, adjacency, side: -1 };
  const expectOracle = (): void => {
    const reference = pushOutReference(valid);
    const built = pushOut.run(valid);
    expect(built.stats).toEqual(reference.stats);
    expect(reference.stats.initialViolations).toBeGreaterThan(0);
    expectClose(built.positions, reference.positions, 1e-7);
  };
  const expectKernelError = (run: () => unknown, what: RegExp): void => {
    const result = outcome(run);
    expect(result.ok).toBe(false);
    if (result.ok) return;
    expect(result.error).toBeInstanceOf(WasmKernelError);
    expect((result.error as Error).message).toMatch(what);
    expect((result.error as Error).message).not.toMatch(/memory access|out of bounds|aborted/);
    expect((result.error as Error).cause).toBeDefined();
  };
  const failed = /^the collision step failed for this body; the next body is processed afresh$/;

  it('after buffers sized past memory (an abort in the allocator)', () => {
    expectOracle();
    expectKernelError(() => pushOut.callRaw((e) => e.setup(2 ** 30, 2 ** 30, 2 ** 30)), failed);
    expectOracle();
  });

  it('after a triangle naming a vertex past the buffers (memory access out of bounds)', () => {
    expectOracle();
    let trap: unknown = null;
    expectKernelError(() => pushOut.callRaw((e) => {
      e.setup(n, mesh.faces.length / 3, adjacency.neighbors.length);
      const faces = new Uint32Array(e.memory.buffer, e.facesPtr(), mesh.faces.length);
      faces.set(mesh.faces);
      faces[4] = 0x10000000;
      new Float32Array(e.memory.buffer, e.fixedPtr(), 3 * n).set(valid.fixed);
      try {
        e.pushOut(-1, 0.0025, 0.0001, 50, 1, 5, 0.0025, 0.01, 60, 1e-8, mesh.faces.length / 3, mesh.faces.length / 3, 0.005, 0);
      } catch (error) {
        trap = error;
        throw error;
      }
    }), failed);
    expect(trap).toBeInstanceOf(WebAssembly.RuntimeError);
    expectOracle();
    // Twice over, and the wrap clearance too.
    expectKernelError(() => pushOut.callRaw((e) => e.setup(-1, -1, -1)), failed);
    const all = new Uint8Array(n).fill(1);
    expect(pushOut.clearSkinOverWrap(valid.free, valid.fixed, mesh.faces, all, adjacency))
      .toEqual(clearSkinOverWrap(valid.free, valid.fixed, mesh.faces, all, adjacency, PUSH_OUT_DEFAULTS));
    expectOracle();
  });

  it('in the bone warp', () => {
    const k = 5;
    const random = seeded(3);
    const system = rbfSystem(k, Float32Array.from({ length: 3 * k }, () => random() - 0.5));
    const coefficients = Float64Array.from({ length: 3 * (k + 4) }, () => random() - 0.5);
    const points = Float32Array.from({ length: 30 }, () => random() - 0.5);
    const reference = warpPointsReference(system, coefficients, points);
    expectKernelError(() => warp.callRaw((e) => e.rbfSetup(2 ** 30, 2 ** 30)), /^the bone warp failed for this body; the next body is processed afresh$/);
    expect(Array.from(warp.warp(system, coefficients, points, new Float32Array(points.length)))).toEqual(Array.from(reference));
  });
});

function rbfSystem(k: number, templateCenters: Float32Array): RbfSystem {
  return { centerCount: k, centers: Int32Array.from({ length: k }, (_, i) => i), templateCenters, lu: new Float64Array(0),
    pivots: new Int32Array(0), templateWrap: null };
}

describe('the WebAssembly bone warp and its oracle give the same verdict', () => {
  const rbfCase = fc.record({
    k: fc.integer({ min: 0, max: 12 }),
    count: fc.integer({ min: 0, max: 13 }),
    seed: fc.integer(),
    scale: fc.constantFrom(1, 1, 1e-6, 1e3, 1e30),
    weights: fc.constantFrom(1e-3, 1, 1e3),
    mutation: fc.oneof(
      { arbitrary: fc.constant({ kind: 'none' as const, index: 0, value: 0 }), weight: 4 },
      fc.record({ kind: fc.constantFrom('point' as const, 'center' as const, 'coefficient' as const), index: fc.nat(),
        value: fc.constantFrom(NaN, Infinity, -Infinity, 3.4e38, -0) }),
      fc.record({ kind: fc.constantFrom('coefficients' as const, 'centers' as const, 'out' as const, 'points' as const, 'centerCount' as const),
        index: fc.constant(0), value: fc.constantFrom(-1, 1, 0.5) }),
    ),
  });
  it('on generated systems and hostile variations of them', () => {
    fc.assert(fc.property(rbfCase, ({ k, count, seed, scale, weights, mutation: m }) => {
      const random = seeded(seed);
      let centers = Float32Array.from({ length: 3 * k }, () => scale * (random() - 0.5));
      let coefficients = Float64Array.from({ length: 3 * (k + 4) }, () => weights * (random() - 0.5));
      let points = Float32Array.from({ length: 3 * count }, () => scale * (random() - 0.5));
      let outLength = points.length;
      let centerCount = k;
      const at = (length: number): number => (length > 0 ? m.index % length : -1);
      if (m.kind === 'point' && at(points.length) >= 0) points[at(points.length)] = m.value;
      if (m.kind === 'center' && at(centers.length) >= 0) centers[at(centers.length)] = m.value;
      if (m.kind === 'coefficient') coefficients[at(coefficients.length)] = m.value;
      if (m.kind === 'coefficients') coefficients = new Float64Array(Math.max(0, coefficients.length + m.value));
      if (m.kind === 'centers') centers = new Float32Array(Math.max(0, centers.length + 3 * m.value));
      if (m.kind === 'points') points = new Float32Array(Math.max(0, points.length + 1));
      if (m.kind === 'out') outLength = Math.max(0, outLength + 3 * m.value);
      if (m.kind === 'centerCount') centerCount = k + m.value;
      const system = { ...rbfSystem(k, centers), centerCount };
      if (m.kind === 'points') outLength = points.length;
      const reference = outcome(() => warpPointsReference(system, coefficients, points, new Float32Array(outLength)));
      const built = outcome(() => warp.warp(system, coefficients, points, new Float32Array(outLength)));
      if (!sameVerdict(reference, built) || !reference.ok || !built.ok) return;
      expectClose(built.value, reference.value, 1e-6);
    }), RUNS);
  });
});
