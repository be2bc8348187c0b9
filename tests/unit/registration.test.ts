/** Raw-scan registration on the real female bundle (onnxruntime-web in node, the TypeScript
 * closest-point search): raw-like scans made from a known body (the example scan of a test
 * subject: female-c, 1.55 m and BMI 19, a body near the middle of the population; the tall
 * female-a, 1.87 m and BMI 13.9, registers at 36 mm median from a posed cloud, one of the
 * bodies far from the mean that the scan benchmark measures), posed by the rig, resampled to a topology of their own, soles cut away, 1 mm of
 * noise, stray points, turned and moved a little, are registered back to a skin in the template's
 * topology and the rest pose; a ball, a chair, a torso alone and the legs alone are refused; a
 * cancelled registration says so; the shape step alone on exact targets settles near the model's
 * own fit and stays there. Skipped without the bundle. The figures measured go into each
 * test's annotations. */
import { beforeAll, describe, expect, it } from 'vitest';
import { registerScan, REGISTRATION_ADAM } from '../../src/fit/registration/registerScan';
import { ShapeSearch } from '../../src/fit/registration/shapeStep';
import { RegistrationRefused, type PlacedScan, type Registration, type RegistrationModel, type RegistrationProgress } from '../../src/fit/registration/registrationTypes';
import { REFERENCE_CLOSEST_POINTS } from '../../src/geometry/closestPoint';
import { regressJoints } from '../../src/geometry/skinning';
import type { ModelInfo } from '../../src/model/bundleTypes';
import { loadBody } from './rawScanPlacementCases';
import { hasRegistrationBundle, registrationModel } from './registrationModel';
import { ball, chair, heightBand, poseBody, rawScan, testPose, type PosedBody } from './registrationScans';

const sex = 'female';

/** Per-vertex distances (mm) of two skins, sorted. */
function sortedErrors(a: ArrayLike<number>, b: ArrayLike<number>): Float32Array {
  const out = new Float32Array(a.length / 3);
  for (let v = 0; v < out.length; v++) out[v] = 1000 * Math.hypot(a[3 * v] - b[3 * v], a[3 * v + 1] - b[3 * v + 1], a[3 * v + 2] - b[3 * v + 2]);
  return out.sort();
}
const at = (sorted: Float32Array, q: number): number => sorted[Math.round(q * (sorted.length - 1))];

async function refusal(run: Promise<unknown>): Promise<RegistrationRefused> {
  try { await run; } catch (e) { if (e instanceof RegistrationRefused) return e; throw e; }
  throw new Error('the scan was not refused');
}

describe.skipIf(!hasRegistrationBundle(sex))('registering a raw scan on the bundle', () => {
  let model: RegistrationModel;
  let info: ModelInfo;
  let truth: Float32Array;
  let body: PosedBody;
  let meanError: number;
  const n = () => 3 * info.vertex_count;

  beforeAll(async () => {
    ({ model, info } = await registrationModel(sex));
    truth = loadBody('female-c-mm.obj', 0.001).positions;
    body = poseBody(model.rig, truth, testPose(model.rig));
    const mean = (await model.fit.decode(Float32Array.from(info.mean_code))).slice(0, n());
    meanError = at(sortedErrors(mean, truth), 0.5);
  }, 120_000);

  /** The angle (degrees) between the left upper arm (shoulder → elbow) as registered and as posed. */
  async function shoulderAngleDeg(registration: Registration): Promise<number> {
    const rest = (await model.fit.decode(registration.code)).slice(0, n());
    const joints = regressJoints(model.rig, rest);
    const posedJoint = (j: number): number[] => [0, 1, 2].map((r) => {
      const o = 12 * j + 4 * r;
      return registration.transforms[o] * joints[3 * j] + registration.transforms[o + 1] * joints[3 * j + 1]
        + registration.transforms[o + 2] * joints[3 * j + 2] + registration.transforms[o + 3];
    });
    const shoulder = model.rig.jointNames.indexOf('shoulder.L'), elbow = model.rig.jointNames.indexOf('elbow.L');
    const found = posedJoint(elbow).map((x, i) => x - posedJoint(shoulder)[i]);
    // The truth as the scan has it: posed, then turned by 4° and moved (rawScan's defaults).
    const truthArm = [0, 1, 2].map((i) => body.joints[3 * elbow + i] - body.joints[3 * shoulder + i]);
    const rt = body.transforms;
    const arm = [0, 1, 2].map((r) => rt[12 * shoulder + 4 * r] * truthArm[0] + rt[12 * shoulder + 4 * r + 1] * truthArm[1] + rt[12 * shoulder + 4 * r + 2] * truthArm[2]);
    const c = Math.cos((4 * Math.PI) / 180), s = Math.sin((4 * Math.PI) / 180);
    const want = [c * arm[0] - s * arm[1], s * arm[0] + c * arm[1], arm[2]];
    const dot = found.reduce((sum, x, i) => sum + x * want[i], 0);
    return (Math.acos(Math.min(1, dot / (Math.hypot(...found) * Math.hypot(...want)))) * 180) / Math.PI;
  }

  async function registered(scan: PlacedScan, annotate: (message: string) => Promise<unknown>) {
    const progress: RegistrationProgress[] = [];
    const registration = await registerScan(model, scan, REFERENCE_CLOSEST_POINTS, { onProgress: (p) => progress.push(p) });
    const rest = sortedErrors(registration.restSkin, truth);
    const shoulder = await shoulderAngleDeg(registration);
    const ms = Object.entries(registration.stageMs).map(([stage, t]) => `${stage} ${t.toFixed(0)}`).join(', ');
    await annotate(`${scan.points.length / 3} points: rest skin vs truth median ${at(rest, 0.5).toFixed(1)} mm, p90 `
      + `${at(rest, 0.9).toFixed(1)} mm (mean body ${meanError.toFixed(1)} mm); scan to surface median `
      + `${registration.scanToModelMedianMm.toFixed(2)} mm, p90 ${registration.scanToModelP90Mm.toFixed(2)} mm; coverage `
      + `${(100 * registration.coverage).toFixed(1)} %; upper arm off by ${shoulder.toFixed(1)}°; ${registration.ms.toFixed(0)} ms (${ms})`);
    return { registration, rest, shoulder, progress };
  }

  it('registers a posed point cloud with its soles cut, noise and stray points', async ({ annotate }) => {
    const scan = rawScan(body.posed, model.faces, { seed: 7, kind: 'cloud' });
    const { registration, rest, shoulder, progress } = await registered(scan, annotate);
    expect(registration.restSkin.length).toBe(n());
    expect(registration.posedSkin.length).toBe(n());
    expect(registration.scanToModelMm.length).toBe(scan.points.length / 3);
    // Measured with the model before the wide population, on the example body of its own test
    // split: 32.5 mm median, p90 43.7 mm (the mean body: 57 mm; the model's fit alone 35 and
    // 48 mm), and 1.9 mm from the scan's points to the surface (the model alone 3.1 mm): a point
    // cloud registers far worse than a mesh (see the mesh case below).
    expect(at(rest, 0.5)).toBeLessThan(0.8 * meanError);
    expect(at(rest, 0.5)).toBeLessThan(35);
    expect(at(rest, 0.9)).toBeLessThan(47);
    expect(registration.scanToModelMedianMm).toBeLessThan(2.2);
    expect(registration.coverage).toBeGreaterThan(0.7);
    expect(shoulder).toBeLessThan(8);
    for (const stage of ['indexing', 'pose-and-shape', 'detail', 'distances'] as const) {
      expect(progress.some((p) => p.stage === stage)).toBe(true);
      expect(registration.stageMs[stage]).toBeGreaterThan(0);
    }
    expect(progress.filter((p) => p.stage === 'pose-and-shape').length).toBe(registration.iterations);
  }, 120_000);

  it('registers a posed mesh of its own topology with its soles cut, noise and stray points', async ({ annotate }) => {
    const scan = rawScan(body.posed, model.faces, { seed: 11, kind: 'mesh' });
    const { registration, rest, shoulder } = await registered(scan, annotate);
    // Measured 12.9 mm median (p90 24.5 mm; the mean body 62.7 mm), 2.0 mm from the scan to the
    // surface. The model before the wide population reached 7.9 mm on the example body of its
    // own test split, and the retrained one 9.5 mm on that body: a dense mesh takes away four
    // fifths of the mean body's error, held here at three quarters at least.
    expect(at(rest, 0.5)).toBeLessThan(0.25 * meanError);
    expect(at(rest, 0.5)).toBeLessThan(15);
    expect(at(rest, 0.9)).toBeLessThan(33);
    expect(registration.scanToModelMedianMm).toBeLessThan(2.2);
    expect(registration.coverage).toBeGreaterThan(0.9);
    expect(shoulder).toBeLessThan(8);
  }, 120_000);

  it('settles the shape on exact targets from the mean body, and keeps a good fit where the coarse steps walk away', async ({ annotate }) => {
    const weights = new Float32Array(info.vertex_count).fill(1);
    const restOf = async (search: ShapeSearch) => (await model.fit.decode(search.code)).slice(0, n());
    const settled = new ShapeSearch(model.fit, new Float32Array(model.fit.codeSize), REGISTRATION_ADAM);
    await settled.fit(truth, weights, 30, true);
    const fitted = at(sortedErrors(await restOf(settled), truth), 0.5);
    // From the settled code: ten more calls of the settling fit, and three coarse Adam steps.
    const again = new ShapeSearch(model.fit, settled.units, REGISTRATION_ADAM);
    await again.fit(truth, weights, 10, true);
    const kept = at(sortedErrors(await restOf(again), truth), 0.5);
    const coarse = new ShapeSearch(model.fit, settled.units, REGISTRATION_ADAM);
    for (let step = 0; step < 3; step++) coarse.step((await coarse.evaluate(coarse.units, truth, weights)).gradient);
    const walked = at(sortedErrors(await restOf(coarse), truth), 0.5);
    await annotate(`exact targets: settled ${fitted.toFixed(1)} mm median, settled again ${kept.toFixed(1)} mm, three coarse steps on ${walked.toFixed(1)} mm`);
    // Measured 3.0, 3.0 and 15.6 mm.
    expect(fitted).toBeLessThan(3.5);
    expect(kept).toBeLessThanOrEqual(fitted + 0.05);
    expect(walked).toBeGreaterThan(2 * fitted);
  }, 120_000);

  it('refuses a ball of a body\'s size and a chair as not a body', async ({ annotate }) => {
    const sphere = await refusal(registerScan(model, ball(1, 1.7, 40_000), REFERENCE_CLOSEST_POINTS));
    expect(sphere.reason).toBe('not-a-body');
    const seat = await refusal(registerScan(model, chair(3, 40_000), REFERENCE_CLOSEST_POINTS));
    expect(seat.reason).toBe('not-a-body');
    expect(seat.figure?.measure).toBe('median-distance');
    await annotate(`ball: ${sphere.message} chair: ${seat.message}`);
  }, 120_000);

  it('refuses a torso alone and the legs alone as too partial', async ({ annotate }) => {
    const scan = rawScan(body.posed, model.faces, { seed: 7, kind: 'cloud', strayPoints: 0 });
    const torso = await refusal(registerScan(model, heightBand(scan, 0.85, 1.4), REFERENCE_CLOSEST_POINTS));
    expect(torso.reason).toBe('too-partial');
    const legs = await refusal(registerScan(model, heightBand(scan, 0, 0.8), REFERENCE_CLOSEST_POINTS));
    expect(legs.reason).toBe('too-partial');
    expect(legs.message).toMatch(/0\.\d\d m tall/);
    await annotate(`torso: ${torso.message} legs: ${legs.message}`);
  }, 120_000);

  it('stops with a cancellation between graph calls, and before it starts', async () => {
    const scan = rawScan(body.posed, model.faces, { seed: 5, kind: 'cloud', points: 20_000 });
    let calls = 0;
    const counting = { ...model, fit: { ...model.fit, vertexCount: model.fit.vertexCount, codeSize: model.fit.codeSize, units: model.fit.units,
      decode: (code: Float32Array) => { calls++; return model.fit.decode(code); },
      start: (skin: Float32Array) => { calls++; return model.fit.start(skin); },
      lossAndGradient: (code: Float32Array, t: Float32Array, w: Float32Array) => { calls++; return model.fit.lossAndGradient(code, t, w); } } };
    const stopped = await refusal(registerScan(counting, scan, REFERENCE_CLOSEST_POINTS, { isCancelled: () => calls >= 4 }));
    expect(stopped.reason).toBe('cancelled');
    expect(calls).toBe(4);
    const before = await refusal(registerScan(model, scan, REFERENCE_CLOSEST_POINTS, { isCancelled: () => true }));
    expect(before.reason).toBe('cancelled');
  }, 120_000);
});
