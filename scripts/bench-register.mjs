/** The page half of the raw-scan benchmark: the sample that `python -m training scan-benchmark
 * --sex S --out DIR` writes (DIR/scan-benchmark-<sex>-sample/: held-out bodies posed away from the
 * rest pose, remeshed to topologies of their own at about 20k, 200k and 1M vertices, holed, noisy,
 * with stray points and a floor, in any units, axes and facing, some as point clouds; and files
 * that are no standing body), registered in the page through the scan panel's own flow
 * (window.__tailorme.scan.registerFile, src/ui/testHook.ts). The files reach the page from its own
 * origin (the sample linked into the served build for the run; a Playwright route would not see
 * the page's fetches, which its service worker makes), so the bytes cross no process boundary as
 * text. Figures:
 *   scan_registration_skin_mm        per-vertex Euclidean distance of the registered skin (template
 *                                    topology, rest pose) to the body's true rest skin, both in the
 *                                    model's frame as they are (the registration undoes the scan's
 *                                    place, heading and pose); {median, p90} over all vertices of all
 *                                    registered scans. scan_registration_skin_aligned_mm: the same
 *                                    after the rigid move (Horn) that best lays one on the other
 *   scan_registration_wrap_mm        the fitted person's skeleton wrap outside region E against the
 *                                    body's own skeleton layer (src/fit/skeletonError.ts through
 *                                    scan.skeletonErrorMm); {median, p90} over the scans
 *   scan_registration_scan_to_model_mm  each scan point's distance to the registered surface in the
 *                                    scan's pose; {median, p90} over the scans of each scan's median
 *                                    and of each scan's p90
 *   scan_registration_placement_ok_pct  body scans whose automatic placement got the units, the
 *                                    mirror, the up axis (within 20°) and the facing (within 30°)
 *                                    right (also those registration then refused; none placed: wrong)
 *   scan_registration_bodies_refused body scans the page refused (no figures of their own)
 *   scan_registration_ms_p50_<density>  file handed to the panel → registered person shown
 *   scan_registration_peak_mb        the tab's peak resident memory (VmHWM of the renderer processes)
 *   scan_registration_refused_ok     refused test files / all test files that are no body
 * Without the sample it says which command makes it and skips. */
import { existsSync, lstatSync, readdirSync, readFileSync, symlinkSync, unlinkSync } from 'node:fs';
import { resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { benchBase, benchVersions, commandOptions, median, percentile, readSampleFile, showSex, startBench } from './bench-page.mjs';

export const SCAN_SAMPLE_FORMAT = 'tailorme-scan-benchmark-sample/1';
export const DEFAULT_SCAN_BENCHMARK_DIR = 'training/reports';
/** Deadlines: one registration (reading, placing, registering, the fit), and the rest. */
const REGISTER_DEADLINE_MS = 180_000;
const WAIT_DEADLINE_MS = 120_000;
/** Placement is right when the composite of the truth's and the placement's moves turns the up
 * axis by no more than this, and the front (in the floor's plane) by no more than FACING_OK_DEG. */
const UP_OK_DEG = 20;
const FACING_OK_DEG = 30;

export const registerTargets = {
  scan_registration_skin_mm: ['median ≤ 5, p90 ≤ 8', (v) => v.median <= 5 && v.p90 <= 8],
  scan_registration_skin_aligned_mm: ['', null],
  scan_registration_wrap_mm: ['median ≤ 8', (v) => v.median <= 8],
  scan_registration_scan_to_model_mm: ['median ≤ 1.5', (v) => v.median <= 1.5],
  scan_registration_placement_ok_pct: ['≥ 98', (v) => v >= 98],
  scan_registration_ms_p50_20k: ['', null],
  scan_registration_ms_p50_200k: ['≤ 5000', (v) => v <= 5000],
  scan_registration_ms_p50_1m: ['≤ 15000', (v) => v <= 15000],
  scan_registration_peak_mb: ['≤ 1536', (v) => v <= 1536],
  scan_registration_refused_ok: ['all', (v) => typeof v === 'string' && v.split('/')[0] === v.split('/')[1]],
};

export const scanSampleDirectory = (dir, sex) => `${dir.replace(/\/+$/, '')}/scan-benchmark-${sex}-sample`;

function float32File(path, count) {
  const bytes = readFileSync(path);
  if (bytes.length !== 4 * count) throw new Error(`${path}: ${bytes.length} bytes, not ${count} float32 values`);
  const out = new Float32Array(count);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  for (let i = 0; i < count; i++) out[i] = view.getFloat32(4 * i, true);
  if (!out.every(Number.isFinite)) throw new Error(`${path}: a coordinate is not finite`);
  return out;
}

/** The bundle's region-E mask (topology.json), as the vertices outside it. */
function verticesOutsideE(sex) {
  const topology = JSON.parse(readFileSync(`public/models/${sex}/topology.json`, 'utf8'));
  const mask = Buffer.from(topology.e_mask_u8_base64, 'base64');
  const outside = [];
  for (let v = 0; v < mask.length; v++) if (mask[v] === 0) outside.push(v);
  return Int32Array.from(outside);
}

/** The sample's manifest, checked field by field; every refusal names the file and the field. */
export function readScanSample(dir, sex) {
  const { manifest, fail } = readSampleFile(dir, SCAN_SAMPLE_FORMAT, sex);
  if (!Number.isInteger(manifest.vertex_count) || manifest.vertex_count <= 0) fail('vertex_count is not a positive whole number');
  if (!Array.isArray(manifest.scans) || manifest.scans.length === 0) fail('scans is not a list of at least one scan');
  const scans = manifest.scans.filter((scan) => scan?.bench === true).map((scan, k) => {
    const where = `scans[${k}]${typeof scan?.id === 'string' ? ` (${scan.id})` : ''}`;
    if (typeof scan.id !== 'string' || typeof scan.file !== 'string') fail(`${where}: id and file must be strings`);
    if (!existsSync(`${dir}/${scan.file}`)) fail(`${where}: its file ${scan.file} is missing from ${dir}`);
    if (scan.expect !== 'body' && scan.expect !== 'refuse') fail(`${where}: expect is ${JSON.stringify(scan.expect)}, not "body" or "refuse"`);
    if (scan.expect === 'refuse') return { id: scan.id, file: scan.file, expect: 'refuse', kind: scan.kind ?? null };
    const toFile = scan.to_file;
    if (!toFile || toFile.rotation?.length !== 9 || !(toFile.scale > 0) || toFile.translation?.length !== 3) {
      fail(`${where}: to_file needs rotation (9), scale (> 0), mirrored and translation (3)`);
    }
    if (typeof scan.density !== 'string') fail(`${where}: density must be a string such as "200k"`);
    const count = 3 * manifest.vertex_count;
    // "1M" or "1m": one density by either name.
    return { id: scan.id, file: scan.file, expect: 'body', density: scan.density.toLowerCase(), vertices: scan.vertices ?? null,
      pointCloud: scan.point_cloud === true, toFile, bodyStats: scan.body_stats ?? null,
      truthSkin: float32File(`${dir}/${scan.truth_skin}`, count), truthWrap: float32File(`${dir}/${scan.truth_wrap}`, count) };
  });
  if (scans.length === 0) fail('no scan is marked bench: true');
  return { seed: manifest.seed ?? null, sex, scans };
}

/** Row-major 3×3 helpers. */
const matMul = (a, b) => Array.from({ length: 9 }, (_, k) => {
  const r = Math.floor(k / 3);
  const c = k % 3;
  return a[3 * r] * b[c] + a[3 * r + 1] * b[3 + c] + a[3 * r + 2] * b[6 + c];
});
const apply = (m, v) => [0, 1, 2].map((r) => m[3 * r] * v[0] + m[3 * r + 1] * v[1] + m[3 * r + 2] * v[2]);
const FLIP_X = [-1, 0, 0, 0, 1, 0, 0, 0, 1];
const IDENTITY = [1, 0, 0, 0, 1, 0, 0, 0, 1];
const degreesBetween = (a, b) => {
  const cos = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (Math.hypot(...a) * Math.hypot(...b));
  return (Math.acos(Math.max(-1, Math.min(1, cos))) * 180) / Math.PI;
};

/** Whether the placement undid the file's move: the model's frame → file (truth) → model (page)
 * keeps the scale, the handedness, the up axis and the front. */
export function placementCheck(toFile, placement) {
  const truthLinear = matMul(toFile.rotation, toFile.mirrored ? FLIP_X : IDENTITY);
  const pageLinear = matMul(placement.rotation, placement.mirrored ? FLIP_X : IDENTITY);
  const composite = matMul(pageLinear, truthLinear);
  const scale = placement.scale * toFile.scale;
  const det = composite[0] * (composite[4] * composite[8] - composite[5] * composite[7])
    - composite[1] * (composite[3] * composite[8] - composite[5] * composite[6])
    + composite[2] * (composite[3] * composite[7] - composite[4] * composite[6]);
  const up = apply(composite, [0, 0, 1]);
  const front = apply(composite, [0, -1, 0]);
  const upDeg = degreesBetween(up, [0, 0, 1]);
  const facingDeg = degreesBetween([front[0], front[1], 0], [0, -1, 0]);
  const ok = Math.abs(scale - 1) < 0.02 && det > 0 && upDeg <= UP_OK_DEG && facingDeg <= FACING_OK_DEG;
  return { ok, scale: +scale.toFixed(4), handedness: det > 0 ? 'kept' : 'mirrored', up_error_deg: +upDeg.toFixed(1), facing_error_deg: +facingDeg.toFixed(1) };
}

/** The rotation (row-major) and translation that best move `from` onto `to` (Horn's quaternion
 * method: the largest eigenvector of a symmetric 4 × 4, by Jacobi sweeps). */
export function bestRigid(from, to) {
  const n = from.length / 3;
  const ca = [0, 0, 0];
  const cb = [0, 0, 0];
  for (let i = 0; i < n; i++) for (let k = 0; k < 3; k++) {
    ca[k] += from[3 * i + k] / n;
    cb[k] += to[3 * i + k] / n;
  }
  const s = new Float64Array(9);
  for (let i = 0; i < n; i++) for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) {
    s[3 * r + c] += (from[3 * i + r] - ca[r]) * (to[3 * i + c] - cb[c]);
  }
  const [xx, xy, xz, yx, yy, yz, zx, zy, zz] = s;
  const m = [
    [xx + yy + zz, yz - zy, zx - xz, xy - yx],
    [yz - zy, xx - yy - zz, xy + yx, zx + xz],
    [zx - xz, xy + yx, -xx + yy - zz, yz + zy],
    [xy - yx, zx + xz, yz + zy, -xx - yy + zz],
  ];
  const v = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
  for (let sweep = 0; sweep < 50; sweep++) {
    let off = 0;
    for (let p = 0; p < 4; p++) for (let q = p + 1; q < 4; q++) off += m[p][q] ** 2;
    if (off < 1e-30) break;
    for (let p = 0; p < 4; p++) for (let q = p + 1; q < 4; q++) {
      if (Math.abs(m[p][q]) < 1e-300) continue;
      const theta = (m[q][q] - m[p][p]) / (2 * m[p][q]);
      const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
      const c = 1 / Math.sqrt(t * t + 1);
      const sn = t * c;
      for (let k = 0; k < 4; k++) {
        const mkp = m[k][p];
        const mkq = m[k][q];
        m[k][p] = c * mkp - sn * mkq;
        m[k][q] = sn * mkp + c * mkq;
      }
      for (let k = 0; k < 4; k++) {
        const mpk = m[p][k];
        const mqk = m[q][k];
        m[p][k] = c * mpk - sn * mqk;
        m[q][k] = sn * mpk + c * mqk;
      }
      for (let k = 0; k < 4; k++) {
        const vkp = v[k][p];
        const vkq = v[k][q];
        v[k][p] = c * vkp - sn * vkq;
        v[k][q] = sn * vkp + c * vkq;
      }
    }
  }
  let best = 0;
  for (let k = 1; k < 4; k++) if (m[k][k] > m[best][best]) best = k;
  const [w, x, y, z] = [v[0][best], v[1][best], v[2][best], v[3][best]];
  const rotation = [
    w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y),
    2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x),
    2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z,
  ];
  const moved = apply(rotation, ca);
  return { rotation, translation: [cb[0] - moved[0], cb[1] - moved[1], cb[2] - moved[2]] };
}

/** Per-vertex Euclidean distances (mm) of `registered` to `truth`, as they are or after the best
 * rigid move. */
export function restSkinDistancesMm(registered, truth, aligned = false) {
  const { rotation, translation } = aligned ? bestRigid(registered, truth) : { rotation: IDENTITY, translation: [0, 0, 0] };
  const n = truth.length / 3;
  const out = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    const p = apply(rotation, [registered[3 * i], registered[3 * i + 1], registered[3 * i + 2]]);
    out[i] = 1000 * Math.hypot(p[0] + translation[0] - truth[3 * i], p[1] + translation[1] - truth[3 * i + 1], p[2] + translation[2] - truth[3 * i + 2]);
  }
  return out;
}

/** Whether `pid` descends from this node process (the bench's own browser, not another one). */
function descendsFromUs(pid) {
  for (let depth = 0; depth < 12 && pid > 1; depth++) {
    const parent = Number(/PPid:\s+(\d+)/.exec(readFileSync(`/proc/${pid}/status`, 'utf8'))?.[1]);
    if (parent === process.pid) return true;
    pid = parent;
  }
  return false;
}

/** Peak resident memory (MB) of this bench's browser renderer processes: the tab with its workers. */
function rendererPeakMb() {
  let peak = 0;
  for (const entry of readdirSync('/proc')) {
    if (!/^\d+$/.test(entry)) continue;
    try {
      if (!readFileSync(`/proc/${entry}/cmdline`, 'utf8').includes('--type=renderer') || !descendsFromUs(Number(entry))) continue;
      const hwm = Number(/VmHWM:\s+(\d+) kB/.exec(readFileSync(`/proc/${entry}/status`, 'utf8'))?.[1]);
      if (hwm > peak) peak = hwm;
    } catch { /* a process that ended */ }
  }
  return peak ? Math.round(peak / 1024) : null;
}

/** Where the sample is linked into the served build (dist/) while the bench runs. */
const ROUTE = '__bench-scan/';
const LINK = `dist/${ROUTE.slice(0, -1)}`;

function unlinkSample() {
  try {
    if (lstatSync(LINK).isSymbolicLink()) unlinkSync(LINK);
  } catch { /* not there */ }
}

/** Registers one file in the page; the bytes come from the page's own origin (the route below). */
async function registerInPage(page, scan, outsideE) {
  return page.evaluate(async ({ url, name, truthSkin, truthWrap, vertices, registerMs, waitMs }) => {
    const hook = window.__tailorme;
    const within = (what, promise, ms) => Promise.race([promise,
      new Promise((_, reject) => setTimeout(() => reject(new Error(`scan benchmark: ${what} took over ${ms / 1000} s`)), ms))]);
    const bytes = await (await fetch(url)).arrayBuffer();
    const report = await within(`the registration of ${name}`, hook.scan.registerFile(name, bytes), registerMs);
    if (report.refused || !truthSkin) return { report, skeletonMm: null };
    const skeletonMm = await within(`the skeleton error of ${name}`,
      hook.scan.skeletonErrorMm(new Float32Array(truthSkin), new Float32Array(truthWrap), Int32Array.from(vertices)), waitMs);
    return { report, skeletonMm };
  }, { url: `${benchBase}${ROUTE}${encodeURIComponent(scan.file)}`, name: scan.file,
    truthSkin: scan.truthSkin ? Array.from(scan.truthSkin) : null, truthWrap: scan.truthWrap ? Array.from(scan.truthWrap) : null,
    vertices: Array.from(outsideE), registerMs: REGISTER_DEADLINE_MS, waitMs: WAIT_DEADLINE_MS });
}

const round = (v, d = 3) => (Number.isFinite(v) ? +v.toFixed(d) : null);
const spread = (values) => (values.length ? { median: round(median(values)), p90: round(percentile(values, 90)) } : null);

/** Runs the scan benchmark on an open bench page. Returns null (with a note) when the sample is
 * missing; else the figures to merge into the bench's results and the whole report. */
export async function benchRegister(page, { sex, notes, dir = DEFAULT_SCAN_BENCHMARK_DIR, limit = Infinity }) {
  const sampleDir = scanSampleDirectory(dir, sex);
  if (!existsSync(`${sampleDir}/manifest.json`)) {
    notes.push(`scan benchmark: no sample at ${sampleDir}/manifest.json; make it with \`python -m training scan-benchmark --sex ${sex} --out ${dir}\` `
      + '(or point --scan-benchmark-dir at its folder); skipped');
    return null;
  }
  const started = performance.now();
  const sample = readScanSample(sampleDir, sex);
  // --scan-limit N: the first N scans of each density and of the other files (a quick look, not a figure).
  const taken = {};
  sample.scans = sample.scans.filter((scan) => {
    const group = scan.density ?? scan.expect;
    taken[group] = (taken[group] ?? 0) + 1;
    return taken[group] <= limit;
  });
  if (Number.isFinite(limit)) notes.push(`scan benchmark: only the first ${limit} scans of each density and of the other files (--scan-limit)`);
  const outsideE = verticesOutsideE(sex);
  unlinkSample();
  symlinkSync(resolve(sampleDir), LINK);
  try {
    return await registerSample(page, { sex, notes, sample, sampleDir, outsideE, started });
  } finally {
    unlinkSample();
  }
}

async function registerSample(page, { sex, notes, sample, sampleDir, outsideE, started }) {
  await page.waitForFunction(() => !!window.__tailorme?.scan?.registerFile, null, { timeout: WAIT_DEADLINE_MS });
  await showSex(page, sex, 'scan benchmark', WAIT_DEADLINE_MS);
  const rows = [];
  const pooledSkin = [];
  const pooledAligned = [];
  for (const scan of sample.scans) {
    const { report, skeletonMm } = await registerInPage(page, scan, outsideE);
    const row = { id: scan.id, file: scan.file, expect: scan.expect, kind: scan.kind ?? null, density: scan.density ?? null,
      point_cloud: scan.pointCloud ?? null, body_stats: scan.bodyStats ?? null, refused: report.refused === true };
    if (report.refused) {
      Object.assign(row, { refusal: { stage: report.stage, reason: report.reason, message: report.message },
        placement: scan.toFile && report.placement ? placementCheck(scan.toFile, report.placement) : null });
    } else {
      const distances = scan.truthSkin ? restSkinDistancesMm(report.registeredRestSkin, scan.truthSkin) : null;
      const aligned = scan.truthSkin ? restSkinDistancesMm(report.registeredRestSkin, scan.truthSkin, true) : null;
      if (distances) for (const d of distances) pooledSkin.push(d);
      if (aligned) for (const d of aligned) pooledAligned.push(d);
      Object.assign(row, {
        ms_to_shown: Math.round(report.msToShown), stage_ms: report.stageMs, scan_points: report.scanPointCount,
        placement: scan.toFile ? placementCheck(scan.toFile, report.placement) : null,
        placement_words: { unit: report.placement.unit, up: report.placement.up, facing: report.placement.facing, confident: report.placement.confident },
        skin_mm: distances ? { median: round(median(distances)), p90: round(percentile(distances, 90)), mean: round(distances.reduce((a, b) => a + b, 0) / distances.length) } : null,
        skin_aligned_mm: aligned ? { median: round(median(aligned)), p90: round(percentile(aligned, 90)) } : null,
        wrap_mm: round(skeletonMm), scan_to_model_mm: { median: round(report.scanToModelMm.median), p90: round(report.scanToModelMm.p90) },
        coverage: round(report.coverage), fit_mae_mm: round(report.fitMaeMm),
      });
    }
    row.peak_mb_so_far = rendererPeakMb();
    rows.push(row);
    console.log(`scan benchmark ${scan.id}: ${row.refused ? `refused (${row.refusal.reason}: ${row.refusal.message})`
      : `skin ${row.skin_mm?.median} / ${row.skin_mm?.p90} mm, wrap ${row.wrap_mm} mm, scan→model ${row.scan_to_model_mm.median} mm, `
        + `placement ${row.placement?.ok ? 'ok' : 'WRONG'}, ${row.ms_to_shown} ms`}`);
  }
  const bodies = rows.filter((r) => r.expect === 'body');
  const registered = bodies.filter((r) => !r.refused);
  const others = rows.filter((r) => r.expect === 'refuse');
  const msOf = (density) => registered.filter((r) => r.density === density).map((r) => r.ms_to_shown);
  const peaks = rows.map((r) => r.peak_mb_so_far).filter(Number.isFinite);
  const figures = {
    scan_registration_scans: bodies.length,
    scan_registration_bodies_refused: bodies.length - registered.length,
    scan_registration_skin_mm: spread(pooledSkin),
    scan_registration_skin_aligned_mm: spread(pooledAligned),
    scan_registration_wrap_mm: spread(registered.map((r) => r.wrap_mm).filter(Number.isFinite)),
    scan_registration_scan_to_model_mm: registered.length ? {
      median: round(median(registered.map((r) => r.scan_to_model_mm.median))),
      p90: round(median(registered.map((r) => r.scan_to_model_mm.p90))) } : null,
    // Of all body scans: one refused before it was placed counts as placed wrongly; one that
    // registration refused counts by the placement it had.
    scan_registration_placement_ok_pct: bodies.length ? round((100 * bodies.filter((r) => r.placement?.ok).length) / bodies.length, 1) : null,
    scan_registration_ms_p50_20k: msOf('20k').length ? Math.round(median(msOf('20k'))) : null,
    scan_registration_ms_p50_200k: msOf('200k').length ? Math.round(median(msOf('200k'))) : null,
    scan_registration_ms_p50_1m: msOf('1m').length ? Math.round(median(msOf('1m'))) : null,
    scan_registration_peak_mb: peaks.length ? Math.max(...peaks) : null,
    scan_registration_refused_ok: `${others.filter((r) => r.refused).length}/${others.length}`,
  };
  for (const density of ['20k', '200k', '1m']) {
    const some = registered.filter((r) => r.density === density);
    if (some.length) figures[`scan_registration_skin_mm_median_${density}`] = round(median(some.map((r) => r.skin_mm.median)));
  }
  const seconds = Math.round((performance.now() - started) / 1000);
  notes.push(`scan benchmark: ${rows.length} files of ${sampleDir} (seed ${sample.seed}) through the scan panel: ${registered.length} of `
    + `${bodies.length} bodies registered, ${others.filter((r) => r.refused).length} of ${others.length} other files refused; `
    + `skin median ${figures.scan_registration_skin_mm?.median ?? '—'} mm (pooled over vertices, in the model's frame; `
    + `${figures.scan_registration_skin_aligned_mm?.median ?? '—'} mm after the best rigid move); ${seconds} s`);
  const report = { sample: { dir: sampleDir, format: SCAN_SAMPLE_FORMAT, seed: sample.seed, files: rows.length }, ...figures, scans: rows,
    scan_benchmark_seconds: seconds };
  return { figures, report };
}

/** `node scripts/bench-register.mjs [--sex S] [--scan-benchmark-dir DIR] [--scan-limit N] [--no-build]`: the scan
 * benchmark alone (`npm run bench -- --only register` does the same inside the bench). */
async function main() {
  const option = commandOptions();
  const sex = option('sex', 'female');
  const { browser, close } = await startBench({ build: !process.argv.includes('--no-build') });
  try {
    const page = await browser.newPage();
    await page.goto(`${benchBase}#sex=${sex}`);
    await page.waitForFunction(() => window.__tailorme !== undefined, null, { timeout: WAIT_DEADLINE_MS });
    const notes = [];
    const result = await benchRegister(page, { sex, notes, dir: option('scan-benchmark-dir', DEFAULT_SCAN_BENCHMARK_DIR),
      limit: Number(option('scan-limit', Infinity)) });
    console.log(JSON.stringify({ sex, versions: benchVersions(browser), ...(result?.report ?? {}), notes }, null, 2));
  } finally {
    await close();
  }
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) await main();
