/** The scan figures of `npm run bench`, measured in the same page as the viewer's,
 * through the app's test hook window.__tailorme.scan (src/ui/testHook.ts), i.e. the panel's
 * own flow and its workers:
 *   fit_ms            file bytes in hand → converged fit: parse, validate, units and alignment
 *                     in the scan worker (page clock) + skin encoder, start steps, Adam over fit.onnx and the
 *                     final decode in the model worker (worker clock); per example the median of
 *                     --scan-repeats fits after one warm-up fit, then the median over examples
 *   fit_steps         Adam steps of that fit (objective evaluations)
 *   fit_skin_mae_mm   (mean over the examples) the paper's mean absolute error, Eq. (10): mean |dx|, |dy|, |dz| of the
 *                     fitted model skin g(z̃) against the example scan as imported (the held-out
 *                     subject with its 1 mm Gaussian noise per coordinate, aligned to the model;
 *                     the noise alone is ≈ 0.8 mm there); fit_skin_euclidean_mm beside it is the
 *                     mean per-vertex Euclidean distance (noise alone ≈ 1.6 mm). Not the shown
 *                     person, which is the scan itself at z̃ (Eq. 11)
 *   postprocess_ms    one edit after a fit, in the model worker: delta edit, face symmetrization,
 *                     smoothing, head stitching, push-out, RBF bone re-embedding (Section 5);
 *                     median over the edits below on every example
 *   protrusions_after_postprocess  skeleton-wrap vertices (outside region E) outside the skin
 *                     (winding-number test, src/postprocess/containment.ts), summed over
 *                     --scan-samples random bodies at 2σ of the bench's sex (skin kept, Eq. 6)
 *                     and the fitted examples (the fitted person and each edit)
 *   wasm_vs_ts_speedup  the push-out's TypeScript oracle ÷ its WebAssembly build on the same
 *                     input (the last edit's, made again in the bench's audit worker,
 *                     src/fit/scanAudit.worker.ts), median of 5 runs each, median over examples
 * Edits per example: waist −5 cm and −3 cm (soft tissue only: the wrap is kept), arm +3 cm and
 * +2 cm (skeleton: the skin is kept), and two random bodies at 2σ (skin kept). Beside the
 * figures, scan.soft_edits: wrap vertices outside the skin after 10 soft-tissue-only samples at
 * 2σ per example (the inferred skeleton kept), a case left open (docs/notes/record.md). */
import { readFileSync } from 'node:fs';

const median = (values) => {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted.length ? sorted[Math.floor(sorted.length / 2)] : null;
};
const mean = (values) => (values.length ? values.reduce((a, b) => a + b, 0) / values.length : null);
const round = (value, digits = 1) => (value === null || value === undefined ? null : +value.toFixed(digits));

/** Seeds of the random bodies: the protrusion audit's, each example's two random edits, and
 * each example's soft-tissue-only samples. */
export const SCAN_SEEDS = { scan_random_bodies: 20261214, scan_example_edits: 77, scan_soft_edits: 4242 };
/** Soft-tissue-only samples per example (the skeleton kept, as the panel keeps it), at the
 * panel's default spread. */
const SOFT_EDITS = { count: 10, spreadSigma: 2 };

/** Targets in bench.mjs's format: name → [text, test]. */
export const scanTargets = {
  fit_ms: ['≤ 1500', (v) => v <= 1500],
  fit_steps: ['', null],
  fit_skin_mae_mm: ['≤ 3', (v) => v <= 3],
  postprocess_ms: ['≤ 150', (v) => v <= 150],
  protrusions_after_postprocess: ['= 0', (v) => v === 0],
  protrusion_bodies: ['', null],
  wasm_vs_ts_speedup: ['≥ 2', (v) => v >= 2],
};

async function switchSex(page, sex) {
  await page.evaluate(async (sex) => {
    const hook = window.__tailorme;
    if (hook.state().sex === sex) return;
    document.getElementById(`sex-${sex}`).click();
    for (let i = 0; i < 600 && (hook.state().sex !== sex || hook.info().sex !== sex); i++) await new Promise((r) => setTimeout(r, 100));
    await hook.whenIdle();
  }, sex);
}

/** One example: `repeats` timed fits, then the edits, each audited for protrusions. */
async function benchExample(page, example, repeats) {
  return page.evaluate(async ({ file, repeats, seed, softSeed, soft }) => {
    const hook = window.__tailorme;
    const fits = [];
    for (let r = 0; r < repeats; r++) {
      fits.push(await hook.scan.fitExample(file));
      await hook.whenIdle();
    }
    const audits = [(await hook.scan.audit(null, 'skin')).bodies[0]];
    const fitted = hook.state().code.slice();
    const latents = window.__tailormeLatents;
    const cm = (name, delta) => {
      const i = latents.findIndex((l) => l.name === name);
      const code = fitted.slice();
      code[i] += delta / 100 / latents[i].std_m;
      return code;
    };
    const edits = [cm('waist_circumference', -5), cm('waist_circumference', -3), cm('arm_length', 3), cm('arm_length', 2),
      ...hook.scan.randomCodes(2, 2, seed)];
    const postprocess = [];
    const steps = [];
    let race = null;
    for (let e = 0; e < edits.length; e++) {
      await hook.timeDecode(edits[e]);
      await hook.whenIdle();
      const person = hook.scan.lastPerson();
      postprocess.push(person.postprocessMs);
      steps.push(person.postprocessStepsMs);
      const audit = await hook.scan.audit(null, 'skin', e === edits.length - 1 ? 5 : 0);
      audits.push(audit.bodies[0]);
      if (audit.race) race = audit.race;
      await hook.timeDecode(fitted);
      await hook.whenIdle();
    }
    // Soft-tissue-only samples at 2σ on the person: the panel keeps the inferred skeleton and
    // moves the skin over it (the wrap side of Section 5.2). Reported beside the figure.
    const softEdits = [];
    for (const code of hook.scan.randomCodes(soft.count, soft.spreadSigma, softSeed, 'soft', Array.from(fitted))) {
      await hook.timeDecode(code);
      await hook.whenIdle();
      const body = (await hook.scan.audit(null, 'skin')).bodies[0];
      softEdits.push({ outside: body.outsideSkeleton, deepestMm: body.deepestOutsideMm });
    }
    await hook.timeDecode(fitted);
    await hook.whenIdle();
    return { fits, audits, postprocess, steps, race, softEdits };
  }, { file: example.file, repeats, seed: SCAN_SEEDS.scan_example_edits, softSeed: SCAN_SEEDS.scan_soft_edits, soft: SOFT_EDITS });
}

/** Runs the scan part on an open bench page; returns the figures to merge into results. */
export async function benchScan(page, { sex, notes, samples = 200, repeats = 3, examplesPath = 'public/examples/examples.json' }) {
  const listing = JSON.parse(readFileSync(examplesPath, 'utf8')).examples ?? [];
  const examples = [...listing].sort((a, b) => (a.sex === sex ? 0 : 1) - (b.sex === sex ? 0 : 1));
  if (examples.length === 0) {
    notes.push(`scan: no examples in ${examplesPath}`);
    return {};
  }
  await page.waitForFunction(() => !!window.__tailorme?.scan && !document.querySelector('.scan-panel button:disabled'), null, { timeout: 120_000 })
    .catch(() => {});
  const perExample = [];
  let warmedSex = null;
  for (const example of examples) {
    await switchSex(page, example.sex ?? sex);
    // Latent descriptions of the sex shown (measurement scales for the cm edits).
    await page.evaluate(async (sex) => {
      const response = await fetch(`models/${sex}/model.json`);
      window.__tailormeLatents = (await response.json()).latents.map((l) => ({ name: l.name, std_m: l.measurement?.std_m ?? 1 }));
    }, example.sex ?? sex);
    if (warmedSex !== example.sex) {
      // Warm-up: sessions created, wasm compiled and JIT warm before anything is timed.
      await page.evaluate((file) => window.__tailorme.scan.fitExample(file).then(() => window.__tailorme.whenIdle()), example.file);
      warmedSex = example.sex;
    }
    const run = await benchExample(page, example, repeats);
    const fitMs = run.fits.map((f) => f.importMs + f.fit.fitMs);
    perExample.push({
      file: example.file, sex: example.sex, units: example.units,
      fit_ms: round(median(fitMs)), fit_ms_runs: fitMs.map((v) => round(v)),
      import_ms: round(median(run.fits.map((f) => f.importMs))),
      fit_worker_ms: round(median(run.fits.map((f) => f.fit.fitMs))),
      to_person_ms: round(median(run.fits.map((f) => f.toPersonMs))),
      fit_steps: run.fits[0].fit.steps, stop_reason: run.fits[0].fit.stopReason,
      fit_skin_mae_mm: round(run.fits[0].fit.maeMm, 2), start_skin_mae_mm: round(run.fits[0].fit.startMaeMm, 2),
      encoder_skin_mae_mm: round(run.fits[0].fit.encoderMaeMm, 2),
      fit_skin_euclidean_mm: round(run.fits[0].fit.fittedSkinToScanMm, 2),
      postprocess_ms: round(median(run.postprocess)), postprocess_runs_ms: run.postprocess.map((v) => round(v)),
      postprocess_steps_ms: Object.fromEntries(Object.keys(run.steps[0] ?? {}).map((k) => [k, round(median(run.steps.map((s) => s[k] ?? 0)))])),
      protrusions: run.audits.map((a) => a.outsideSkeleton), protrusions_with_e: run.audits.map((a) => a.outsideAll),
      soft_edit_protrusions: run.softEdits.map((b) => b.outside),
      soft_edit_deepest_outside_mm: round(Math.max(0, ...run.softEdits.map((b) => b.deepestMm))),
      push_out_race: run.race,
    });
  }
  // Random model bodies of the bench's sex, post-processed in the bench's audit worker, in chunks.
  await switchSex(page, sex);
  const random = await page.evaluate(async ({ count, seed }) => {
    const hook = window.__tailorme;
    const codes = hook.scan.randomCodes(count, 2, seed);
    const bodies = [];
    for (let k = 0; k < codes.length; k += 20) bodies.push(...(await hook.scan.audit(codes.slice(k, k + 20), 'skin')).bodies);
    return bodies;
  }, { count: samples, seed: SCAN_SEEDS.scan_random_bodies });

  const allEdits = perExample.flatMap((e) => e.postprocess_runs_ms);
  const exampleBodies = perExample.flatMap((e) => e.protrusions);
  const randomCounts = random.map((b) => b.outsideSkeleton);
  const counts = [...randomCounts, ...exampleBodies];
  const softCounts = perExample.flatMap((e) => e.soft_edit_protrusions);
  const races = perExample.map((e) => e.push_out_race).filter(Boolean);
  const results = {
    fit_ms: round(median(perExample.map((e) => e.fit_ms))),
    fit_steps: median(perExample.map((e) => e.fit_steps)),
    fit_skin_mae_mm: round(mean(perExample.map((e) => e.fit_skin_mae_mm)), 2),
    fit_skin_euclidean_mm: round(mean(perExample.map((e) => e.fit_skin_euclidean_mm)), 2),
    postprocess_ms: round(median(allEdits)),
    protrusions_after_postprocess: counts.reduce((a, b) => a + b, 0),
    protrusion_bodies: counts.filter((c) => c > 0).length,
    wasm_vs_ts_speedup: races.length ? round(median(races.map((r) => r.typescriptMs / r.wasmMs)), 2) : null,
    scan: {
      examples: perExample,
      random_samples: { count: random.length, spread_sigma: 2, fixed_layer: 'skin',
        protrusions: randomCounts.reduce((a, b) => a + b, 0), bodies_with_protrusions: randomCounts.filter((c) => c > 0).length,
        protrusions_with_e: random.reduce((a, b) => a + b.outsideAll, 0),
        postprocess_ms_p50: round(median(random.map((b) => b.postprocessMs))),
        final_violations: random.reduce((a, b) => a + (b.pushOut?.finalViolations ?? 0), 0) },
      example_bodies: { count: exampleBodies.length, protrusions: exampleBodies.reduce((a, b) => a + b, 0),
        bodies_with_protrusions: exampleBodies.filter((c) => c > 0).length },
      soft_edits: { count: softCounts.length, spread_sigma: SOFT_EDITS.spreadSigma, fixed_layer: 'wrap', protrusions: softCounts.reduce((a, b) => a + b, 0),
        bodies_with_protrusions: softCounts.filter((c) => c > 0).length,
        deepest_outside_mm: Math.max(0, ...perExample.map((e) => e.soft_edit_deepest_outside_mm)) },
    },
  };
  notes.push(`scan: fit_ms = import (scan worker) + encoder, start steps, Adam and final decode (model worker), median over ${perExample.length} examples of the median of ${repeats} fits each`);
  notes.push('scan: fit_skin_mae_mm = Eq. (10), mean |dx|,|dy|,|dz| of the fitted model skin g(z̃) to the imported example scan (held-out subject + 1 mm noise per coordinate, ≈ 0.8 mm from noise alone); fit_skin_euclidean_mm = mean per-vertex distance (≈ 1.6 mm from noise)');
  notes.push(`scan: protrusions = skeleton-wrap vertices outside the skin, ${random.length} random bodies at 2σ (${results.scan.random_samples.protrusions} in ${results.scan.random_samples.bodies_with_protrusions}) + ${exampleBodies.length} fitted-example bodies (${results.scan.example_bodies.protrusions} in ${results.scan.example_bodies.bodies_with_protrusions})`);
  const soft = results.scan.soft_edits;
  notes.push(`scan: not in that figure: ${soft.count} soft-tissue-only samples at ${soft.spread_sigma}σ on the fitted examples (skeleton kept) leave ${soft.protrusions} wrap vertices outside the skin in ${soft.bodies_with_protrusions} bodies, the farthest ${soft.deepest_outside_mm} mm outside (scan.soft_edits)`);
  for (const e of perExample) {
    notes.push(`scan ${e.file}: fit ${e.fit_ms} ms (${e.fit_steps} steps, ${e.stop_reason}), g(z̃)→scan ${e.fit_skin_mae_mm} mm (Eq. 10; ${e.fit_skin_euclidean_mm} mm Euclidean), post-processing ${e.postprocess_ms} ms ${JSON.stringify(e.postprocess_steps_ms)}, protrusions ${e.protrusions.join('/')}`);
  }
  return results;
}
