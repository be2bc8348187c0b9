/** Registration of a raw scan: the model's shape code, pose and placement that explain a scan of
 * any topology already placed in the model's frame, then per-vertex detail, giving a skin in the
 * template's topology and rest pose (registrationTypes.ts has the contract).
 *
 * Stages: indexing (the scan's closest-point index and a fixed sample of its points, built
 * once); pose and shape: the start is the skin encoder's code of the mean body grown to the
 * scan's height (a body part starts from the mean body, its height along the body searched:
 * startPlacement.ts); the first iterations fit the pose and placement alone; then, iterated: decode the code's rest skin, its joints by the rig's regressor,
 * pose it by linear blend skinning, pair model and scan both ways with rejection (the largest
 * pair distance shrinking from iteration to iteration), a pose step with the shape fixed
 * (poseFit.ts), the targets taken back to the rest pose, and a shape step over fit.onnx
 * (shapeStep.ts: coarse Adam steps), twice early on also the skin encoder's code of the targets
 * where that fits them better; then settling rounds: pairs at the last distance, a pose step,
 * and the shape fitted to those targets held fixed by the page's fit loop, which keeps the best
 * code it evaluates, so that a good fit stays one (the truth's own code and pose are a fixed
 * point of these rounds, as they are not of the coarse steps); detail: the posed model skin
 * deformed onto the scan by non-rigid ICP with annealed stiffness (nonRigidStage.ts), where the
 * model's shape space cannot follow it, taken back to the rest pose, then smooth per-vertex
 * offsets along the normals (detailOffsets.ts); distances: every scan point's distance to the
 * registered surface, and coverage. The scan is refused when its proportions are not a standing
 * person's, or when the model body does not explain it (judged on the model's fit, before the
 * free-form stage, which would hug a chair as well as a body), or when it covers too little of
 * one (scanRefusal.ts). */
import type { ClosestPointSearch } from '../../geometry/closestPoint';
import { boundaryTriangles, pairModelToScan, pairScanToModel, type RejectionRules, type ScanToModelPairs } from '../../geometry/correspondences';
import { vertexNormals } from '../../geometry/normals';
import { blendSkin, poseTransforms, regressJoints, restPose, unblendSkin, type JointPose, type PoseTransforms } from '../../geometry/skinning';
import type { AdamSettings } from '../adam';
import { BROWSER_FIT, type FitSettings } from '../fitLoop';
import { DEFAULT_DETAIL, detailOffsets, edgeGraph, type DetailSettings } from './detailOffsets';
import { DEFAULT_NON_RIGID, nonRigidFit, type NonRigidSettings } from './nonRigidStage';
import { pairTargets } from './pairTargets';
import { DEFAULT_POSE_FIT, fitPose, type PoseFitSettings } from './poseFit';
import {
  RegistrationRefused, type ClosestPointKernel, type PlacedScan, type Registration, type RegistrationControl,
  type RegistrationModel, type RegistrationStage,
} from './registrationTypes';
import { sampleScan } from './scanSample';
import { MIN_STANDING_HEIGHT_M, refuseByFit, refuseByProportions, scanProportions } from './scanRefusal';
import { ShapeSearch } from './shapeStep';
import { startTranslation } from './startPlacement';
import { coverageOf, quantileOfSorted, scanToSurface } from './surfaceDistances';

export interface RegistrationSettings {
  /** Iterations of pairing, pose and shape. */
  iterations: number;
  /** Largest pair distance at the first and at the last iteration (geometric in between), m. */
  startDistanceM: number;
  endDistanceM: number;
  /** Largest angle between paired normals, degrees. */
  maxNormalAngleDeg: number;
  /** Scan points paired toward the model on each iteration. */
  samplePoints: number;
  /** Coarse Adam steps (fit.onnx calls) per iteration. */
  shapeSteps: number;
  /** First iterations that fit the pose and placement alone, on the mean body. */
  poseOnlyIterations: number;
  /** Iterations (0-based) at whose start the skin encoder's code of the targets is tried. */
  encoderIterations: readonly number[];

  /** The coarse steps' Adam, whose state lives across the iterations. */
  adam: AdamSettings;
  /** Rounds after the iterations, each pairing at the last distance, a pose step, and the
   * shape fitted to the targets frozen for the round by the fit loop `shapeFit` in at most
   * `settleSteps` fit.onnx calls, from the better of the code so far and the skin encoder's. */
  settleRounds: number;
  settleSteps: number;
  shapeFit: FitSettings;
  pose: PoseFitSettings;
  /** Largest pair distance of the last pose step, m. */
  detailDistanceM: number;
  /** The non-rigid stage (the page's 'detail' stage). */
  nonRigid: NonRigidSettings;
  /** The detail step after it, or null. */
  detail: DetailSettings | null;
  /** A template vertex with a scan point this near counts as covered, m. */
  coverageRadiusM: number;
}

/** Adam of the coarse shape steps: momentum (β1 0.9) carries the code on along the directions
 * that the closest-point targets keep asking for from one iteration to the next, where the
 * paper's sign-like steps (β 0.5, lr 0.075 σ) take several times as many fit.onnx calls to get
 * as far from the mean body. Its normalized steps keep their length however well the code fits,
 * so it also walks away from a good fit (from the true body's own code, 2.8 to 15 mm of rest
 * skin error in three steps): the settling rounds end the search instead. */
export const REGISTRATION_ADAM: AdamSettings = { learningRate: 0.2, beta1: 0.9, beta2: 0.99, weightDecay: 7.5e-5, epsilon: 1e-8 };

export const DEFAULT_REGISTRATION: RegistrationSettings = {
  iterations: 12,
  startDistanceM: 0.1,
  endDistanceM: 0.025,
  maxNormalAngleDeg: 60,
  samplePoints: 25_000,
  shapeSteps: 3,
  poseOnlyIterations: 3,
  encoderIterations: [5, 7],
  adam: REGISTRATION_ADAM,
  settleRounds: 3,
  settleSteps: 10,
  shapeFit: BROWSER_FIT,
  pose: DEFAULT_POSE_FIT,
  detailDistanceM: 0.015,
  nonRigid: DEFAULT_NON_RIGID,
  detail: DEFAULT_DETAIL,
  coverageRadiusM: 0.01,
};

/** No scan → model pairs, for pairing the model's vertices alone. */
const NO_SCAN_PAIRS: ScanToModelPairs = {
  scanPoint: new Int32Array(0), triangle: new Int32Array(0), barycentric: new Float32Array(0), kept: 0, tooFar: 0, badlyOriented: 0, onBoundary: 0,
};

function cancelled(): RegistrationRefused {
  return new RegistrationRefused('cancelled', 'The registration was cancelled.');
}

/** The targets of the rest pose: the posed targets taken back through each vertex's blended
 * transform; a vertex without a target keeps its rest position. */
function restTargets(model: RegistrationModel, transforms: PoseTransforms, posedTargets: Float32Array, weights: Float32Array,
  rest: Float32Array): Float32Array {
  const back = unblendSkin(model.rig, transforms, posedTargets, new Float32Array(posedTargets.length)) as Float32Array;
  for (let v = 0; v < weights.length; v++) {
    if (weights[v] > 0) continue;
    back[3 * v] = rest[3 * v]; back[3 * v + 1] = rest[3 * v + 1]; back[3 * v + 2] = rest[3 * v + 2];
  }
  return back;
}

/** A skin scaled about its soles' centre so that it stands `height` tall. */
function scaledToHeight(skin: Float32Array, height: number): Float32Array {
  let low = Infinity, high = -Infinity, cx = 0, cy = 0;
  const count = skin.length / 3;
  for (let v = 0; v < count; v++) {
    low = Math.min(low, skin[3 * v + 2]);
    high = Math.max(high, skin[3 * v + 2]);
    cx += skin[3 * v]; cy += skin[3 * v + 1];
  }
  cx /= count; cy /= count;
  const scale = height / (high - low);
  const out = new Float32Array(skin.length);
  for (let v = 0; v < count; v++) {
    out[3 * v] = cx + scale * (skin[3 * v] - cx);
    out[3 * v + 1] = cy + scale * (skin[3 * v + 1] - cy);
    out[3 * v + 2] = low + scale * (skin[3 * v + 2] - low);
  }
  return out;
}

export async function registerScan(model: RegistrationModel, scan: PlacedScan, kernel: ClosestPointKernel,
  control: RegistrationControl = {}, settings: RegistrationSettings = DEFAULT_REGISTRATION): Promise<Registration> {
  const started = performance.now();
  const stageMs: Record<RegistrationStage, number> = { indexing: 0, 'pose-and-shape': 0, detail: 0, distances: 0 };
  let stageStart = started;
  const endStage = (stage: RegistrationStage): void => {
    const now = performance.now();
    stageMs[stage] += now - stageStart;
    stageStart = now;
  };
  const check = (): void => {
    if (control.isCancelled?.()) throw cancelled();
  };
  const progress = (stage: RegistrationStage, fraction: number, scanToModelMm = NaN): void => {
    control.onProgress?.({ stage, fraction, scanToModelMm });
  };
  const fit = model.fit;
  const n = 3 * fit.vertexCount;
  const rig = model.rig;

  // Indexing.
  check();
  progress('indexing', 0);
  const proportions = scanProportions(scan.points);
  refuseByProportions(proportions);
  const partial = proportions.heightM < MIN_STANDING_HEIGHT_M;
  const scanIndex: ClosestPointSearch = scan.faces
    ? await kernel.buildTriangleIndex(scan.points, scan.faces)
    : await kernel.buildPointIndex(scan.points);
  const boundary = scan.faces ? boundaryTriangles(scan.faces) : null;
  const sample = sampleScan(scan.points, scan.faces, settings.samplePoints);
  const graph = edgeGraph(model.faces, fit.vertexCount);
  progress('indexing', 1);
  endStage('indexing');

  // Pose and shape.
  const shape = new ShapeSearch(fit, new Float32Array(fit.codeSize), settings.adam, settings.shapeFit);
  check();
  let rest = (await fit.decode(shape.code)).slice(0, n);
  if (!partial) {
    // The mean body grown or shrunk to the scan's height, and the skin encoder's code of it: a
    // start of the right stature, which closest points alone reach slowly (a body 8 cm short
    // pairs its crown with the sides of the scan's head).
    const scaled = scaledToHeight(rest, proportions.heightM);
    check();
    shape.jumpTo(ShapeSearch.clamped(fit.units.toUnits((await fit.start(scaled)).code)));
    check();
    rest = (await fit.decode(shape.code)).slice(0, n);
  }
  const startSearch = partial ? await kernel.buildTriangleIndex(rest, model.faces) : null;
  let pose: JointPose = { ...restPose(rig), translation: startTranslation(rest, sample.points, partial, startSearch) };
  let joints = regressJoints(rig, rest);
  let transforms = poseTransforms(rig.parents, joints, pose);
  const posed = new Float32Array(n);
  const posedModel = posed;
  // A body part's lowest point is not the soles: its height is the fit's to find.
  const poseSettings: PoseFitSettings = partial ? { ...settings.pose, floorPrior: 0 } : settings.pose;
  let scanToModelMm = NaN;
  const rulesAt = (maxDistanceM: number): RejectionRules => ({ maxDistanceM, maxNormalAngleDeg: settings.maxNormalAngleDeg });
  /** Pairs of the posed skin both ways, as per-vertex targets (posed frame). */
  const pairUp = async (rules: RejectionRules, posed: Float32Array = posedModel, bothWays = true) => {
    const normals = vertexNormals(posed, model.faces);
    const toScan = pairModelToScan(posed, normals, scanIndex, scan.points, null, rules, boundary);
    if (!bothWays) return pairTargets(posed, model.faces, toScan, NO_SCAN_PAIRS, sample.points);
    const modelIndex = await kernel.buildTriangleIndex(posed, model.faces);
    const toModel = pairScanToModel(sample.points, sample.normals, modelIndex, model.faces, normals, rules);
    const distances = new Float32Array(toModel.kept);
    for (let k = 0; k < toModel.kept; k++) {
      const s = 3 * toModel.scanPoint[k], f = 3 * toModel.triangle[k];
      let d2 = 0;
      for (let axis = 0; axis < 3; axis++) {
        let surface = 0;
        for (let c = 0; c < 3; c++) surface += toModel.barycentric[3 * k + c] * posed[3 * model.faces[f + c] + axis];
        d2 += (sample.points[s + axis] - surface) ** 2;
      }
      distances[k] = 1000 * Math.sqrt(d2);
    }
    scanToModelMm = quantileOfSorted(distances.sort(), 0.5);
    return pairTargets(posed, model.faces, toScan, toModel, sample.points);
  };

  const iterations = settings.iterations + settings.settleRounds;
  for (let iteration = 0; iteration < iterations; iteration++) {
    if (iteration > 0 && iteration > settings.poseOnlyIterations) {
      check();
      rest = (await fit.decode(shape.code)).slice(0, n);
      joints = regressJoints(rig, rest);
      transforms = poseTransforms(rig.parents, joints, pose);
    }
    blendSkin(rig, transforms, rest, posed);
    const fraction = settings.iterations > 1 ? Math.min(1, iteration / (settings.iterations - 1)) : 1;
    const maxDistance = settings.startDistanceM * (settings.endDistanceM / settings.startDistanceM) ** fraction;
    const { targets, weights } = await pairUp(rulesAt(maxDistance));
    const posedFit = fitPose(rig, rest, joints, pose, targets, weights, poseSettings);
    pose = posedFit.pose;
    transforms = posedFit.transforms;
    const target = restTargets(model, transforms, targets, weights, rest);
    const settle = iteration >= settings.iterations;
    if (settle) {
      check();
      await shape.fit(target, weights, settings.settleSteps, true, control.isCancelled);
      check();
    }
    const shapeSteps = settle || iteration < settings.poseOnlyIterations ? 0 : settings.shapeSteps;
    for (let step = 0; step < shapeSteps; step++) {
      check();
      let evaluated = await shape.evaluate(shape.units, target, weights);
      if (step === 0 && settings.encoderIterations.includes(iteration)) {
        check();
        const jump = ShapeSearch.clamped(fit.units.toUnits((await fit.start(target)).code));
        check();
        const there = await shape.evaluate(jump, target, weights);
        if (there.loss < evaluated.loss) {
          shape.jumpTo(jump);
          evaluated = there;
        }
      }
      // The step falls over the iterations so that the code settles as the pairs tighten.
      shape.step(evaluated.gradient, 1 - 0.8 * fraction);
    }
    progress('pose-and-shape', (iteration + 1) / iterations, scanToModelMm);
  }
  endStage('pose-and-shape');

  // Detail.
  check();
  const code = shape.code;
  rest = (await fit.decode(code)).slice(0, n);
  joints = regressJoints(rig, rest);
  // One more pose step on the final shape, at the detail step's pair distance.
  transforms = poseTransforms(rig.parents, joints, pose);
  blendSkin(rig, transforms, rest, posed);
  {
    const { targets, weights } = await pairUp(rulesAt(settings.detailDistanceM));
    const posedFit = fitPose(rig, rest, joints, pose, targets, weights, poseSettings);
    pose = posedFit.pose;
    transforms = posedFit.transforms;
  }
  blendSkin(rig, transforms, rest, posed);
  // The model's fit is what the refusals judge: the free-form stage after it would hug a chair.
  const modelDistances = await scanToSurface(kernel, posed, model.faces, sample.points);
  refuseByFit(proportions, modelDistances.medianMm, 1);
  const nonRigid = await nonRigidFit(posed, model.faces, graph, async (skin, maxDistanceM, bothWays) => pairUp(rulesAt(maxDistanceM), skin, bothWays),
    // Region E (head, hands, feet) keeps the model's shape: its fingers pair with their
    // neighbours and its soles with the rims of a cut, and on the example body's mesh scan its
    // 90th percentile of rest skin error grew from 28 to 36 mm when it followed its pairs.
    settings.nonRigid, model.regionE, check,
    (done) => progress('detail', done / (settings.nonRigid.iterations + 1), scanToModelMm));
  const deformedRest = unblendSkin(rig, transforms, nonRigid.skin, new Float32Array(n)) as Float32Array;
  let restSkin = deformedRest;
  let posedSkin = nonRigid.skin;
  if (settings.detail) {
    posed.set(nonRigid.skin);
    const { targets, weights } = await pairUp(rulesAt(settings.detailDistanceM));
    const target = restTargets(model, transforms, targets, weights, deformedRest);
    const detail = detailOffsets(deformedRest, graph, target, weights, settings.detail, vertexNormals(deformedRest, model.faces));
    restSkin = new Float32Array(n);
    for (let i = 0; i < n; i++) restSkin[i] = deformedRest[i] + detail.offsets[i];
    posedSkin = blendSkin(rig, transforms, restSkin, new Float32Array(n)) as Float32Array;
  }
  progress('detail', 1, scanToModelMm);
  endStage('detail');

  // Distances.
  check();
  const distances = await scanToSurface(kernel, posedSkin, model.faces, scan.points);
  const coverage = coverageOf(scanIndex, posedSkin, settings.coverageRadiusM);
  progress('distances', 1, distances.medianMm);
  endStage('distances');
  refuseByFit(proportions, modelDistances.medianMm, coverage);
  return {
    restSkin, posedSkin, code, pose, transforms,
    scanToModelMm: distances.mm, scanToModelMedianMm: distances.medianMm, scanToModelP90Mm: distances.p90Mm,
    coverage, iterations, stageMs, ms: performance.now() - started,
  };
}
