#!/usr/bin/env node
/** The README's summary of the measured figures, made from the report files so that the two
 * never disagree: `npm run figures` rewrites the block between the figures markers in README.md;
 * `--check` only says whether the block is what the reports give (exit 1 when it is not).
 * The paper's figures (CAESAR, an RTX 3090) are constants here: they come from its text, not
 * from a report. */
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

export const START_MARKER = '<!-- figures:start -->';
export const END_MARKER = '<!-- figures:end -->';
const SEXES = ['female', 'male'];

const fixed = (digits) => (value) => value.toFixed(digits);
const meanStd = (digits) => (value) => `${value.mean.toFixed(digits)} ± ${value.std.toFixed(digits)}`;
const count = (value) => value.toLocaleString('en-US');
const megabytes = (value) => (value / 1e6).toFixed(1);
const exponent = (value) => (value === 0 ? '0' : value.toExponential(0));

/** Rows: label, report, how to read one sex's value, its format, the paper's figure. */
const ROWS = [
  ['Training data: subjects in the data report', 'data', (r) => r.subjects, count],
  ['Training population (the build’s): BMI min–max at 1010 kg/m³ (subjects below 17.5 / above 40)', 'population',
    (r) => r.population_coverage, (c) => `${c.bmi.min.toFixed(1)}–${c.bmi.max.toFixed(1)} (${c.bmi.below_17_5} / ${c.bmi.above_40})`],
  ['Training population: age (years), stature (m), min–max', 'population', (r) => r.population_coverage,
    (c) => `${c.age_years.min.toFixed(0)}–${c.age_years.max.toFixed(0)}, ${c.stature_m.min.toFixed(2)}–${c.stature_m.max.toFixed(2)}`],
  ['Thinnest soft tissue over the skeleton wrap (mm)', 'data', (r) => r.min_tissue_thickness_mm, fixed(2)],
  ['Inverted tetrahedra / wrap self-intersections', 'data', (r) => [r.inverted_tets, r.wrap_self_intersections], (v) => v.join(' / ')],
  ['Eq. (1) identity transfer, largest error (mm)', 'data', (r) => r.identity_transfer_max_mm, exponent],
  ['Transfer against ground truth, volumetric (mm)', 'data', (r) => r.gt_transfer_mae_mm.volumetric, fixed(2)],
  ['Autoencoder reconstruction, skin + wrap (mm, Eq. 10)', 'model', (r) => r.ae_mae_mm, meanStd(2), '5.2 ± 1.5 / 5.4 ± 1.5'],
  ['Fit to a skin: skin error (mm)', 'model', (r) => r.fit_skin_mae_mm, meanStd(2), '2.8 ± 0.5 / 2.9 ± 0.5'],
  ['Fit to a skin: skeleton wrap inferred (mm)', 'model', (r) => r.fit_skeleton_mae_mm, meanStd(2), '6.3 ± 1.4 / 6.9 ± 1.7'],
  ['Shifted bodies (age 14–80, BMI 13–50, scanned as a clinic does): skin error of the fit, median / 90th pct. (mm)', 'shifted',
    (r) => [r.fit_skin_mae_mm.median, r.fit_skin_mae_mm.p90], (v) => v.map((x) => x.toFixed(2)).join(' / ')],
  ['Shifted bodies: skeleton wrap inferred, median / 90th pct. (mm)', 'shifted',
    (r) => [r.fit_skeleton_mae_mm.median, r.fit_skeleton_mae_mm.p90], (v) => v.map((x) => x.toFixed(2)).join(' / ')],
  ['Shifted bodies fitted in the page: largest difference from Python (mm)', 'fitPage', (r) => r.page_vs_python_max_abs_mm, fixed(2)],
  ['Raw scans of held-out bodies (posed, holed, noisy, any units and axes): registered skin against the truth, median / 90th pct. (mm)', 'register',
    (r) => [r.scan_registration_skin_mm.median, r.scan_registration_skin_mm.p90], (v) => v.map((x) => x.toFixed(1)).join(' / ')],
  ['Raw scans: placement right (%) / to the registered person at 200k and 1M vertices (ms)', 'register',
    (r) => [r.scan_registration_placement_ok_pct, r.scan_registration_ms_p50_200k, r.scan_registration_ms_p50_1m],
    (v) => `${v[0].toFixed(0)} / ${count(v[1])}, ${count(v[2])}`],
  ['Barlow C: diagonal mean / off-diagonal rms', 'model', (r) => [r.barlow_diag_mean, r.barlow_offdiag_rms], (v) => v.map((x) => x.toFixed(2)).join(' / ')],
  ['Wrap motion under a soft-tissue edit (mm)', 'model', (r) => r.decoupling_wrap_motion_mm, fixed(1)],
  ['Measurement input moved ±3 cm: error of the measured mesh, mean (mm)', 'model', (r) => r.measurement_error_mm.mean, fixed(2)],
  ['Network parameters', 'model', (r) => r.parameters, count, '≈ 2.1 M'],
  ['Training wall time (min)', 'model', (r) => r.train_wall_minutes, fixed(1)],
  ['Browser: cold start to first body (ms)', 'bench', (r) => r.cold_start_ms, count],
  ['Browser: decode apart from rendering, median / 95th percentile (ms)', 'bench', (r) => [r.decode_ms_p50, r.decode_ms_p95], (v) => v.map((x) => x.toFixed(1)).join(' / ')],
  ['Browser: fit an example scan (ms)', 'bench', (r) => r.fit_ms, fixed(0), '< 100 (RTX 3090)'],
  ['Browser: example scans, skin error after the fit (mm)', 'bench', (r) => r.fit_skin_mae_mm, fixed(2)],
  ['Browser: post-processing of a fitted scan (ms)', 'bench', (r) => r.postprocess_ms, fixed(0), '700'],
  ['Browser: bodies with wrap outside the skin after post-processing', 'bench',
    (r) => [r.protrusion_bodies, r.scan.random_samples.count + r.scan.example_bodies.count],
    (v) => `${v[0]} of ${v[1]}`, '1.30 % of 1,697 fits'],
  ['Browser: software WebGL, edit to frame, participant / layered view (ms)', 'render',
    (r) => [r.software_render_participant_ms_p50, r.software_render_layered_ms_p50], (v) => v.map((x) => x.toFixed(0)).join(' / ')],
  ['Weight dial: BMI shown against BMI asked, mean / largest difference (% points)', 'dial',
    (r) => [r.bmi_dial_error_pct.mean, r.bmi_dial_error_pct.max], (v) => v.map((x) => x.toFixed(2)).join(' / ')],
  ['Weight dial: to the new body in the buffers (ms)', 'dial', (r) => r.bmi_dial_ms_p50, fixed(0)],
  ['Bundle download, compressed (MB)', 'bench', (r) => r.bundle_bytes, megabytes],
];

const REPORT_FILES = {
  population: (sex) => `training/reports/population-${sex}.json`,
  data: (sex) => `training/reports/data-report-${sex}.json`,
  model: (sex) => `training/reports/model-report-${sex}.json`,
  shifted: (sex) => `training/reports/fit-benchmark-${sex}.json`,
  fitPage: (sex) => `reports/bench-fit-${sex}.json`,
  register: (sex) => `reports/bench-register-${sex}.json`,
  bench: (sex) => `reports/bench-${sex}.json`,
  dial: (sex) => `reports/bench-dial-${sex}.json`,
  render: (sex) => `reports/bench-render-${sex}.json`,
};

function readJson(root, file) {
  return JSON.parse(readFileSync(join(root, file), 'utf8'));
}

/** The block's Markdown (without the markers), from the reports under `root`. */
export function figuresTable(root) {
  const reports = {};
  for (const [kind, file] of Object.entries(REPORT_FILES)) {
    reports[kind] = Object.fromEntries(SEXES.map((sex) => [sex, readJson(root, file(sex))]));
  }
  const build = readJson(root, 'training/reports/build.json');
  const lines = [
    '| figure | female | male | paper (CAESAR), f / m | report |',
    '|---|---|---|---|---|',
  ];
  for (const [label, kind, read, format, paper = ''] of ROWS) {
    const values = SEXES.map((sex) => format(read(reports[kind][sex])));
    lines.push(`| ${label} | ${values[0]} | ${values[1]} | ${paper} | \`${REPORT_FILES[kind]('<sex>')}\` |`);
  }
  const bench = reports.bench.female;
  lines.push('');
  lines.push(`Model figures on the ${reports.model.female.test_subjects}-subject test split of each sex; ` +
    `browser figures in headless Chromium (${bench.machine}, ${bench.ort_threads} ORT thread, software WebGL). ` +
    `The last \`python -m training build\` took ${build.wall_minutes} min ` +
    '(`training/reports/build.json`). Made by `npm run figures` from those files.');
  return lines.join('\n');
}

/** `readme` with its figures block replaced by `table`; throws when the markers are missing. */
export function withFiguresTable(readme, table) {
  const start = readme.indexOf(START_MARKER);
  const end = readme.indexOf(END_MARKER);
  if (start < 0 || end < start) throw new Error(`README.md needs ${START_MARKER} … ${END_MARKER}`);
  return `${readme.slice(0, start + START_MARKER.length)}\n${table}\n${readme.slice(end)}`;
}

const isMain = process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1];
if (isMain) {
  const root = fileURLToPath(new URL('..', import.meta.url));
  const readmePath = join(root, 'README.md');
  const readme = readFileSync(readmePath, 'utf8');
  const updated = withFiguresTable(readme, figuresTable(root));
  if (process.argv.includes('--check')) {
    if (updated !== readme) {
      console.error('README.md: the figures block differs from the reports; run `npm run figures`');
      process.exit(1);
    }
    console.log('README.md: the figures block matches the reports');
  } else if (updated !== readme) {
    writeFileSync(readmePath, updated);
    console.log('README.md: figures block rewritten from the reports');
  } else {
    console.log('README.md: figures block already up to date');
  }
}
