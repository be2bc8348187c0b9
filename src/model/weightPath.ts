/** The weight dial's path through the code: a body made heavier or thinner by a percentage of
 * its BMI with the soft tissue alone, so the skeleton wrap and the bones cannot move.
 *
 * Direction. Weight change over the whole body, as the training population's tissues vary
 * together: the four circumference inputs (chest, waist, abdomen, hip) grow along their first
 * principal component, and every learned soft-tissue latent follows with its expectation given
 * them under the codes' Gaussian (the bundle's code correlation): d_L = C_LM C_MM⁻¹ u. The
 * decoder turns this one line into a different change for a thin and for a heavy body.
 *
 * Stature. Soft tissue at the crown moves the skin's top a few millimetres along d (1–2.5 mm per
 * σ on the bundled models), so each body gets a stature-keeping direction e: the smallest change
 * of the soft latents (in σ units) that lifts the crown by 1 mm and leaves the BMI alone, from a
 * finite-difference Jacobian at the body; d is corrected to first order, and each point of the
 * path is corrected again by e until its stature is the body's own within STATURE_TOLERANCE_MM.
 *
 * Search. A table along t (one σ-sized step of d per entry) is built once per base body, out to
 * the first points past ±PATH_REACH_PCT; a dial value is found between its two table points by
 * regula falsi on the BMI measured on the decoded mesh (volume / stature², so the density drops
 * out).
 *
 * Shown. What the page shows is not the decoded mesh: the collision step pushes the skin out
 * over the skeleton where a thin body's decoded skin comes within 2.5 mm of it (a fitted
 * person is post-processed as well), which adds volume exactly where the dial thins. Given
 * `shownSizeOf`, each table point is measured as shown too, and a dial value is first carried
 * through the table from shown BMI to decoded BMI (piecewise linear in t), so the body shown
 * has the BMI asked without a collision step per turn. */
import type { LatentInfo } from './bundleTypes';
import { LATENT_LIMIT_SIGMAS } from './latentSpace';

/** What the path measures of a decoded body (its skin, or a fitted person's skin). */
export interface BodySize {
  volumeM3: number;
  heightM: number;
}

/** The size of the body a code decodes to. */
export type SizeOf = (code: Float32Array) => Promise<BodySize>;

export interface WeightSolution {
  code: Float32Array;
  askedPercent: number;
  /** The BMI change the code's body has as shown (% of the base body's BMI): measured on the
   * decoded mesh, carried through the path's table of shown changes. */
  reachedPercent: number;
  /** The BMI change of the decoded mesh itself (%). */
  decodedPercent: number;
  /** Stature of the solution minus the base body's (mm). */
  statureChangeMm: number;
  /** Decodes this solution took (the table's are counted once, in `buildEvaluations`). */
  evaluations: number;
}

/** The dial reaches past its ±30 % so that its ends are inside the table. */
export const PATH_REACH_PCT = 32;
/** Stature held within this of the base body's (the dial's promise is 2 mm). */
export const STATURE_TOLERANCE_MM = 0.3;
/** A solution is accepted within this many BMI percentage points of the value asked. */
export const BMI_TOLERANCE_PCT = 0.05;
/** Table entries on each side of the base at most (t in steps of one d; the latents' ±6 σ
 * limits usually end it first). */
const MAX_TABLE_STEPS = 10;
/** Finite-difference step of each soft latent, in its σ. */
const JACOBIAN_STEP_SIGMAS = 0.5;
const MAX_SOLVE_EVALUATIONS = 6;
const MAX_STATURE_CORRECTIONS = 3;

/** The circumference inputs the population direction grows. */
const CIRCUMFERENCES = ['chest_circumference', 'waist_circumference', 'abdomen_circumference', 'hip_circumference'];

/** The soft-tissue latents the dial may move. */
export function softLatentIndices(latents: readonly LatentInfo[]): number[] {
  return latents.filter((latent) => latent.group === 'soft').map((latent) => latent.index);
}

/** The population's weight direction d (code units, zero outside the soft group); `correlation`
 * is the full n × n code correlation, row-major. */
export function populationWeightDirection(latents: readonly LatentInfo[], correlation: Float64Array): Float64Array {
  const n = latents.length;
  if (correlation.length !== n * n) throw new Error(`the code correlation is not ${n} × ${n}`);
  const measured = latents.filter((l) => l.group === 'soft' && l.kind === 'measurement' && CIRCUMFERENCES.includes(l.name)).map((l) => l.index);
  if (measured.length === 0) throw new Error('the model has no circumference inputs to grow');
  const learned = latents.filter((l) => l.group === 'soft' && !measured.includes(l.index)).map((l) => l.index);
  const sigma = (i: number): number => latents[i].sigma || 1;
  const covariance = (i: number, j: number): number => correlation[i * n + j] * sigma(i) * sigma(j);
  const m = measured.length;
  const cmm = new Float64Array(m * m);
  for (let a = 0; a < m; a++) for (let b = 0; b < m; b++) cmm[a * m + b] = covariance(measured[a], measured[b]);
  const u = leadingEigenvector(cmm, m);
  const weights = solveSymmetric(cmm, m, u);
  const direction = new Float64Array(n);
  measured.forEach((index, a) => (direction[index] = u[a]));
  for (const index of learned) {
    let value = 0;
    for (let a = 0; a < m; a++) value += covariance(index, measured[a]) * weights[a];
    direction[index] = value;
  }
  return direction;
}

/** The eigenvector of the largest eigenvalue (power iteration), its entries' sum positive. */
function leadingEigenvector(matrix: Float64Array, m: number): Float64Array {
  let v = new Float64Array(m).fill(1 / Math.sqrt(m));
  for (let iteration = 0; iteration < 500; iteration++) {
    const next = new Float64Array(m);
    for (let a = 0; a < m; a++) for (let b = 0; b < m; b++) next[a] += matrix[a * m + b] * v[b];
    const norm = Math.hypot(...next);
    if (!(norm > 0)) throw new Error('the circumference covariance is zero');
    for (let a = 0; a < m; a++) next[a] /= norm;
    const change = Math.hypot(...next.map((value, a) => value - v[a]));
    v = next;
    if (change < 1e-12) break;
  }
  if (v.reduce((sum, value) => sum + value, 0) < 0) v = v.map((value) => -value);
  return v;
}

/** Solves A x = b for a small symmetric positive definite A (Gaussian elimination, pivoting). */
export function solveSymmetric(matrix: Float64Array, m: number, rhs: Float64Array): Float64Array {
  const a = Float64Array.from(matrix);
  const x = Float64Array.from(rhs);
  for (let col = 0; col < m; col++) {
    let pivot = col;
    for (let row = col + 1; row < m; row++) if (Math.abs(a[row * m + col]) > Math.abs(a[pivot * m + col])) pivot = row;
    if (Math.abs(a[pivot * m + col]) < 1e-300) throw new Error('a singular system in the weight path');
    if (pivot !== col) {
      for (let k = 0; k < m; k++) [a[col * m + k], a[pivot * m + k]] = [a[pivot * m + k], a[col * m + k]];
      [x[col], x[pivot]] = [x[pivot], x[col]];
    }
    for (let row = col + 1; row < m; row++) {
      const factor = a[row * m + col] / a[col * m + col];
      for (let k = col; k < m; k++) a[row * m + k] -= factor * a[col * m + k];
      x[row] -= factor * x[col];
    }
  }
  for (let row = m - 1; row >= 0; row--) {
    let value = x[row];
    for (let k = row + 1; k < m; k++) value -= a[row * m + k] * x[k];
    x[row] = value / a[row * m + row];
  }
  return x;
}

interface PathPoint {
  t: number;
  /** The stature correction along e at t. */
  s: number;
  /** BMI change of the decoded mesh (%). */
  percent: number;
  /** BMI change of the body as shown (%), when the path knows how it is shown. */
  shown: number;
}

/** One base body's path: build once (a Jacobian and a table, about 70 decodes), then `solve`
 * each dial value with a few decodes. */
export class WeightPath {
  private constructor(
    private readonly base: Float32Array,
    private readonly sizeOf: SizeOf,
    private readonly baseBmi: number,
    private readonly baseHeightM: number,
    private readonly direction: Float64Array,
    private readonly statureStep: Float64Array,
    private readonly low: Float64Array,
    private readonly high: Float64Array,
    /** Sorted by t, the base (t = 0) included. */
    private readonly table: PathPoint[],
  ) {}

  /** Decodes the Jacobian and the table took. */
  buildEvaluations = 0;

  /** The path from `base`; `direction` from populationWeightDirection; `shownSizeOf` measures a
   * code's body as the page shows it (null: as decoded). */
  static async build(base: Float32Array, latents: readonly LatentInfo[], direction: Float64Array, sizeOf: SizeOf,
    shownSizeOf: SizeOf | null = null): Promise<WeightPath> {
    const n = latents.length;
    if (base.length !== n || direction.length !== n) throw new Error(`the weight path needs codes of ${n} latents`);
    const baseSize = await sizeOf(base);
    const baseBmi = baseSize.volumeM3 / baseSize.heightM ** 2;
    if (!(baseBmi > 0) || !Number.isFinite(baseBmi)) throw new Error('the body has no volume to change');
    let evaluations = 1;
    const percentOf = (size: BodySize): number => 100 * (size.volumeM3 / size.heightM ** 2 / baseBmi - 1);
    const mmOf = (size: BodySize): number => 1000 * (size.heightM - baseSize.heightM);

    // The Jacobian of (BMI %, stature mm) over the soft latents, per σ of each.
    const soft = softLatentIndices(latents);
    const gradBmi = new Float64Array(soft.length);
    const gradHeight = new Float64Array(soft.length);
    for (let k = 0; k < soft.length; k++) {
      const index = soft[k];
      const probe = base.slice();
      probe[index] += JACOBIAN_STEP_SIGMAS * (latents[index].sigma || 1);
      const size = await sizeOf(probe);
      evaluations++;
      gradBmi[k] = percentOf(size) / JACOBIAN_STEP_SIGMAS;
      gradHeight[k] = mmOf(size) / JACOBIAN_STEP_SIGMAS;
    }
    // e = Aᵀ (A Aᵀ)⁻¹ [0, 1]: the least change (σ units) with +1 mm of stature and no BMI change.
    const gram = new Float64Array([dot(gradBmi, gradBmi), dot(gradBmi, gradHeight), dot(gradHeight, gradBmi), dot(gradHeight, gradHeight)]);
    const [yBmi, yHeight] = solveSymmetric(gram, 2, new Float64Array([0, 1]));
    const statureStep = new Float64Array(n);
    let heightAlongDirection = 0;
    for (let k = 0; k < soft.length; k++) {
      const sigma = latents[soft[k]].sigma || 1;
      statureStep[soft[k]] = (yBmi * gradBmi[k] + yHeight * gradHeight[k]) * sigma;
      heightAlongDirection += gradHeight[k] * (direction[soft[k]] / sigma);
    }
    const corrected = Float64Array.from(direction, (value, i) => value - heightAlongDirection * statureStep[i]);
    const low = new Float64Array(n);
    const high = new Float64Array(n);
    latents.forEach((latent, i) => {
      const limit = LATENT_LIMIT_SIGMAS * (latent.sigma || 1);
      low[i] = latent.mean - limit;
      high[i] = latent.mean + limit;
    });

    const path = new WeightPath(base, sizeOf, baseBmi, baseSize.heightM, corrected, statureStep, low, high, [{ t: 0, s: 0, percent: 0, shown: 0 }]);
    const shownBase = shownSizeOf ? await shownSizeOf(base) : null;
    const shownBmi = shownBase ? shownBase.volumeM3 / shownBase.heightM ** 2 : baseBmi;
    for (const side of [1, -1]) {
      let s = 0;
      for (let step = 1; step <= MAX_TABLE_STEPS; step++) {
        const t = side * step;
        const point = await path.pointAt(t, s);
        evaluations += point.evaluations;
        let shown = point.percent;
        if (shownSizeOf) {
          const size = await shownSizeOf(path.codeAt(t, point.s));
          evaluations++;
          shown = 100 * (size.volumeM3 / size.heightM ** 2 / shownBmi - 1);
        }
        const previous = path.table[path.table.length - 1];
        path.table.push({ t, s: point.s, percent: point.percent, shown });
        s = point.s;
        // Far enough; or the latents' limits (codeAt clamps at ±6 σ) have stopped the body changing.
        if (side * shown > PATH_REACH_PCT || Math.abs(point.percent - previous.percent) < 0.05) break;
      }
    }
    path.table.sort((a, b) => a.t - b.t);
    path.buildEvaluations = evaluations;
    return path;
  }

  /** The BMI changes the path reaches as shown (% of the base body's BMI). */
  get reach(): { min: number; max: number } {
    const shown = this.table.map((point) => point.shown);
    return { min: Math.min(...shown), max: Math.max(...shown) };
  }

  /** The decoded BMI change whose body is shown with `percent` (through the table, piecewise
   * linear in t; where the shown change is not monotonic the first crossing from the base). */
  private decodedTarget(percent: number): number {
    const table = this.table;
    const zero = table.findIndex((point) => point.t === 0);
    const step = percent > 0 ? 1 : -1;
    for (let i = zero; i + step >= 0 && i + step < table.length; i += step) {
      const a = table[i], b = table[i + step];
      if ((percent - a.shown) * (percent - b.shown) <= 0 && a.shown !== b.shown) {
        const fraction = (percent - a.shown) / (b.shown - a.shown);
        return a.percent + fraction * (b.percent - a.percent);
      }
    }
    // Beyond what is shown anywhere on this side: the point shown farthest out (a thin body's
    // push-out can make the table's end less thin as shown than a point before it).
    let extreme = table[zero];
    for (let i = zero; i >= 0 && i < table.length; i += step) if (step * table[i].shown > step * extreme.shown) extreme = table[i];
    return extreme.percent;
  }

  /** The shown BMI change of a decoded one (the table read the other way). */
  private shownOf(decoded: number): number {
    const table = this.table;
    if (decoded <= table[0].percent) return table[0].shown;
    for (let i = 1; i < table.length; i++) {
      const a = table[i - 1], b = table[i];
      if (decoded <= b.percent) return a.shown + (decoded - a.percent) / (b.percent - a.percent || 1) * (b.shown - a.shown);
    }
    return table[table.length - 1].shown;
  }

  /** The code whose body has the base body's BMI changed by `percent` %, its stature kept; at
   * the path's end when the model cannot go that far (then `reachedPercent` says how far it went). */
  async solve(asked: number): Promise<WeightSolution> {
    if (!Number.isFinite(asked)) throw new Error('the weight change is not a number');
    const table = this.table;
    if (asked === 0) return { code: this.base.slice(), askedPercent: 0, reachedPercent: 0, decodedPercent: 0, statureChangeMm: 0, evaluations: 0 };
    const percent = this.decodedTarget(asked);
    const upper = table.findIndex((point) => point.percent >= percent);
    if (upper === -1 || upper === 0) {
      const end = upper === 0 ? table[0] : table[table.length - 1];
      const point = await this.pointAt(end.t, end.s);
      return this.solution(end.t, point, asked, point.evaluations);
    }
    let a = table[upper - 1];
    let b = table[upper];
    let evaluations = 0;
    let best: { t: number; point: { s: number; percent: number; heightMm: number } } | null = null;
    let side = 0;
    for (let iteration = 0; iteration < MAX_SOLVE_EVALUATIONS; iteration++) {
      // Regula falsi with the Illinois halving, so a curved stretch still closes from both ends.
      let weightA = 1, weightB = 1;
      if (side === -1) weightA = 0.5;
      if (side === 1) weightB = 0.5;
      const fa = (a.percent - percent) * weightA;
      const fb = (b.percent - percent) * weightB;
      const fraction = fa === fb ? 0.5 : fa / (fa - fb);
      const t = a.t + Math.min(1, Math.max(0, fraction)) * (b.t - a.t);
      const s = a.s + (b.s - a.s) * (t - a.t) / (b.t - a.t || 1);
      const point = await this.pointAt(t, s);
      evaluations += point.evaluations;
      if (!best || Math.abs(point.percent - percent) < Math.abs(best.point.percent - percent)) best = { t, point };
      if (Math.abs(point.percent - percent) <= BMI_TOLERANCE_PCT) break;
      if (point.percent < percent) {
        a = { t, s: point.s, percent: point.percent, shown: 0 };
        side = side === -1 ? 0 : 1;
      } else {
        b = { t, s: point.s, percent: point.percent, shown: 0 };
        side = side === 1 ? 0 : -1;
      }
    }
    return this.solution(best!.t, best!.point, asked, evaluations);
  }

  private solution(t: number, point: { s: number; percent: number; heightMm: number }, asked: number, evaluations: number): WeightSolution {
    return { code: this.codeAt(t, point.s), askedPercent: asked, reachedPercent: this.shownOf(point.percent), decodedPercent: point.percent,
      statureChangeMm: point.heightMm, evaluations };
  }

  private codeAt(t: number, s: number): Float32Array {
    const code = new Float32Array(this.base.length);
    for (let i = 0; i < code.length; i++) {
      const value = this.base[i] + t * this.direction[i] + s * this.statureStep[i];
      code[i] = this.direction[i] === 0 && this.statureStep[i] === 0 ? this.base[i] : Math.min(this.high[i], Math.max(this.low[i], value));
    }
    return code;
  }

  /** The body at t, its stature brought back to the base's along e (1 mm of e per mm off). */
  private async pointAt(t: number, s0: number): Promise<{ s: number; percent: number; heightMm: number; evaluations: number }> {
    let s = s0;
    let evaluations = 0;
    let result = { percent: 0, heightMm: 0 };
    for (let correction = 0; correction <= MAX_STATURE_CORRECTIONS; correction++) {
      const size = await this.sizeOf(this.codeAt(t, s));
      evaluations++;
      result = { percent: 100 * (size.volumeM3 / size.heightM ** 2 / this.baseBmi - 1), heightMm: 1000 * (size.heightM - this.baseHeightM) };
      if (Math.abs(result.heightMm) <= STATURE_TOLERANCE_MM || correction === MAX_STATURE_CORRECTIONS) break;
      s -= result.heightMm;
    }
    return { s, ...result, evaluations };
  }
}

function dot(a: Float64Array, b: Float64Array): number {
  let sum = 0;
  for (let i = 0; i < a.length; i++) sum += a[i] * b[i];
  return sum;
}
