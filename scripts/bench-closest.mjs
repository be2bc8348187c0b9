/** What the closest-point search of registration costs (src/geometry/closestPoint.ts, TypeScript,
 * and src/wasm/closestPointWasm.ts, WebAssembly), in Node, single-threaded, on this machine.
 * Not part of `npm test` or `npm run bench`: `npm run build:wasm && node scripts/bench-closest.mjs`.
 *
 * The scan is the example body (public/examples/female-a.obj, the template topology) sampled
 * uniformly over its surface at 200k and 1M points with 1 mm noise per coordinate, as a scanner
 * would hand it over. It prints, for each size and both builds, the median of `--repeats` runs:
 *   build_ms         the k-d tree over the scan's points (for WebAssembly: instance, copy in, build)
 *   model_to_scan_ms the nearest scan point to each of the 13,348 template vertices
 *   model_to_scan_5mm_ms  the same with a largest distance of 5 mm (farther pairs rejected)
 *   far_rejected_ms  the template moved 10 cm forward, a largest distance of 2 cm: most pairs
 *                    rejected (how many is printed)
 *   scan_to_model_ms the closest point on the template's surface (26,692 triangles) to every scan
 *                    point, the tree over the template built once beforehand
 * and how many answers the two builds disagree on (0 expected). Options: --repeats N (default 3),
 * --sizes 200000,1000000. */
import { existsSync, readFileSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import { build } from 'esbuild';

const options = { repeats: 3, sizes: [200_000, 1_000_000] };
for (let i = 2; i < process.argv.length; i += 2) {
  const [name, value] = [process.argv[i], process.argv[i + 1]];
  if (name === '--repeats') options.repeats = Math.max(1, Number.parseInt(value, 10));
  else if (name === '--sizes') options.sizes = value.split(',').map((s) => Number.parseInt(s, 10));
  else throw new Error(`unknown option ${name} (known: --repeats N, --sizes A,B)`);
}

const WASM = 'src/wasm/build/kernels.wasm';
if (!existsSync(WASM)) throw new Error(`${WASM} is missing: run npm run build:wasm first`);

async function loadModules() {
  const entry = [
    "export * from './src/geometry/closestPoint';",
    "export { WasmClosestPoint } from './src/wasm/closestPointWasm';",
    "export { readRawScan } from './src/scan/raw/readRawScan';",
    "export { seededUniform } from './src/model/latentSpace';",
  ].join('\n');
  const bundled = await build({ stdin: { contents: entry, resolveDir: process.cwd(), loader: 'ts' }, bundle: true, format: 'esm',
    platform: 'neutral', write: false, logLevel: 'silent' });
  return import(`data:text/javascript;base64,${Buffer.from(bundled.outputFiles[0].text).toString('base64')}`);
}

const m = await loadModules();
const body = m.readRawScan('female-a.obj', readFileSync('public/examples/female-a.obj'));
const template = { positions: body.positions, faces: body.faces };
const kernels = await m.WasmClosestPoint.fromBytes(readFileSync(WASM));

/** `count` points uniformly over the body's surface (area-weighted triangles), 1 mm noise. */
function sampleScan(count, seed) {
  const random = m.seededUniform(seed);
  const { positions: p, faces: f } = template;
  const triangles = f.length / 3;
  const cumulative = new Float64Array(triangles);
  let total = 0;
  for (let t = 0; t < triangles; t++) {
    const a = 3 * f[3 * t], b = 3 * f[3 * t + 1], c = 3 * f[3 * t + 2];
    const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
    const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
    total += 0.5 * Math.hypot(uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx);
    cumulative[t] = total;
  }
  const out = new Float32Array(3 * count);
  for (let i = 0; i < count; i++) {
    const target = random() * total;
    let lo = 0, hi = triangles - 1;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (cumulative[mid] < target) lo = mid + 1; else hi = mid;
    }
    let s = random(), r = random();
    if (s + r > 1) { s = 1 - s; r = 1 - r; }
    const a = 3 * f[3 * lo], b = 3 * f[3 * lo + 1], c = 3 * f[3 * lo + 2];
    for (let k = 0; k < 3; k++) {
      const noise = 0.001 * (random() + random() + random() - 1.5) * 2;
      out[3 * i + k] = p[a + k] + s * (p[b + k] - p[a + k]) + r * (p[c + k] - p[a + k]) + noise;
    }
  }
  return out;
}

const median = (values) => [...values].sort((a, b) => a - b)[Math.floor(values.length / 2)];

async function timed(run) {
  const started = performance.now();
  const value = await run();
  return { ms: performance.now() - started, value };
}

function disagreements(a, b) {
  let n = 0;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) n++;
  return n;
}

const templateQueries = template.positions;
// The template 10 cm in front of the scan (the body faces −y).
const movedQueries = templateQueries.map((c, i) => (i % 3 === 1 ? c - 0.1 : c));
const templateIndexTs = m.buildTriangleIndex(template.positions, template.faces);
const templateIndexWasm = await kernels.buildTriangleIndex(template.positions, template.faces);

console.log(`closest points: ${templateQueries.length / 3} template vertices, ${template.faces.length / 3} template triangles; `
  + `node ${process.version}, ${cpus().length} cores (${cpus()[0]?.model ?? 'unknown CPU'}, load ${loadavg()[0].toFixed(1)}), `
  + `median of ${options.repeats}`);
const rows = [];
for (const size of options.sizes) {
  const scan = sampleScan(size, 20261224 + size);
  const figures = { ts: { build: [], modelToScan: [], within5mm: [], far: [], scanToModel: [] }, wasm: { build: [], modelToScan: [], within5mm: [], far: [], scanToModel: [] } };
  let mismatch = { modelToScan: 0, scanToModel: 0 };
  let rejected = 0;
  for (let r = 0; r < options.repeats; r++) {
    const tsBuild = await timed(() => m.buildPointIndex(scan));
    const wasmBuild = await timed(() => kernels.buildPointIndex(scan));
    const tsNear = await timed(() => m.nearestPoints(tsBuild.value, templateQueries));
    const wasmNear = await timed(() => wasmBuild.value.nearestPoints(templateQueries));
    const tsWithin = await timed(() => m.nearestPoints(tsBuild.value, templateQueries, { maxDistance: 0.005 }));
    const wasmWithin = await timed(() => wasmBuild.value.nearestPoints(templateQueries, { maxDistance: 0.005 }));
    const tsFar = await timed(() => m.nearestPoints(tsBuild.value, movedQueries, { maxDistance: 0.02 }));
    const wasmFar = await timed(() => wasmBuild.value.nearestPoints(movedQueries, { maxDistance: 0.02 }));
    rejected = tsFar.value.index.filter((i) => i < 0).length;
    const tsSurface = await timed(() => m.closestPointsOnSurface(templateIndexTs, scan));
    const wasmSurface = await timed(() => templateIndexWasm.closestPointsOnSurface(scan));
    figures.ts.build.push(tsBuild.ms); figures.wasm.build.push(wasmBuild.ms);
    figures.ts.modelToScan.push(tsNear.ms); figures.wasm.modelToScan.push(wasmNear.ms);
    figures.ts.within5mm.push(tsWithin.ms); figures.wasm.within5mm.push(wasmWithin.ms);
    figures.ts.far.push(tsFar.ms); figures.wasm.far.push(wasmFar.ms);
    figures.ts.scanToModel.push(tsSurface.ms); figures.wasm.scanToModel.push(wasmSurface.ms);
    mismatch = {
      modelToScan: Math.max(mismatch.modelToScan, disagreements(tsNear.value.index, wasmNear.value.index),
        disagreements(tsWithin.value.index, wasmWithin.value.index), disagreements(tsFar.value.index, wasmFar.value.index)),
      scanToModel: Math.max(mismatch.scanToModel, disagreements(tsSurface.value.triangle, wasmSurface.value.triangle)),
    };
  }
  for (const build of ['ts', 'wasm']) {
    rows.push({
      scan_points: size, build, build_ms: +median(figures[build].build).toFixed(1),
      model_to_scan_ms: +median(figures[build].modelToScan).toFixed(1), model_to_scan_5mm_ms: +median(figures[build].within5mm).toFixed(1),
      far_rejected_ms: +median(figures[build].far).toFixed(1),
      scan_to_model_ms: +median(figures[build].scanToModel).toFixed(1),
    });
  }
  console.log(`${size} scan points: answers that differ between the builds: ${mismatch.modelToScan} of ${templateQueries.length / 3} `
    + `(model → scan), ${mismatch.scanToModel} of ${size} (scan → model); moved 10 cm: ${rejected} of ${templateQueries.length / 3} `
    + 'vertices with no scan point within 2 cm');
}
console.table(rows);
