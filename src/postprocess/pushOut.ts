/** Collision push-out between the two layers, Section 5.2 (Eqs. 6–9), TypeScript reference.
 * It is the oracle for the WebAssembly build (src/wasm/assembly/pushOut.ts) and the fallback when
 * that is not built.
 *
 * One layer is ground truth and stays fixed (the skin when fitting a scan; the wrap when
 * editing soft tissue over a given skeleton); the other ("free") layer is moved so that each
 * of its vertices lies at least `marginM` (2.5 mm) on the required side of the fixed surface:
 * side +1 = beneath it (wrap under skin), side −1 = above it (skin over wrap). Each round:
 *   1. test the free vertices (all in round one, then the ones the last solve moved) against
 *      the fixed layer's closed surface (clearance.ts: the side by winding numbers, the
 *      distance to the closest point, searched only as far as the margin on the required
 *      side; the search over a 2 cm radius had cost most of the push-out);
 *   2. violators V (closer than the margin, or on the wrong side); their triangles' two-ring
 *      joins the collision set C, which only grows from round to round; the per-vertex weight
 *      w_i of a violator rises by 1 when its collision persists from the previous round;
 *   3. minimize Σ‖(Lx)_i − δ̃_i‖² + λ_close Σ_{i∉C} ‖x_i − x̃_i‖² + w_coll Σ_{i∈V} w_i ‖x_i − π(x_i)‖²
 *      over C and a band of two more rings (vertices beyond are held where they are), where L
 *      is the uniform Laplacian, δ̃ the Laplacians at the start of the round (the paper updates
 *      them to the current solution each iteration), x̃ the input and π(x) the point `marginM`
 *      past the closest point into the required side (beneath the tangent plane inside a face). Solved by conjugate gradients on the normal
 *      equations (LᵀL + D) x = Lᵀδ̃ + D t, warm-started.
 * Deviations from the paper, on purpose: the uniform Laplacian instead of cotangent weights
 * (decoded meshes have obtuse triangles whose negative cotangents make the system
 * indefinite), no per-vertex rotations R_i (pushes are millimeters), the one-sided collision
 * term only on violators (a deep vertex in C is not pulled up to 2.5 mm), unnormalized sums.
 * A violator left after `maxRounds` is set onto its target (`projected`) and tested again, for
 * a few passes; one still left is set a few margins beneath (or above) its partner vertex on
 * the fixed layer or onto the mean of its clear neighbours, where the winding test accepts it
 * (`anchored`); `finalViolations` counts those still closer than the margin, `outside` those on
 * the wrong side. */
import { measureClearance, newClearance } from './clearance';
import { validatePushOutInput } from './collisionInput';
import { solidContainment } from './containment';
import { buildSurfaceGrid, type SurfacePoint } from './surfaceQuery';
import { PUSH_OUT_DEFAULTS, type PushOutInput, type PushOutResult, type PushOutSettings, type PushOutStats } from './pushOutContract';

export { PUSH_OUT_DEFAULTS, type PushOutInput, type PushOutResult, type PushOutSettings, type PushOutStats };

/** Hops from a violator that join the collision set (the violators' triangles' two-ring), and
 * rings around the collision set that form the band. */
const COLLISION_HOPS = 3;
const BAND_RINGS = 2;
const PROJECTION_PASSES = 8;
/** Offsets tried (1, 2, 4, 8 margins) when a violator is anchored to its partner vertex. */
const ANCHOR_STEPS = 4;
/** Passes that set a still-violating vertex to the mean of its clear neighbours. */
const NEIGHBOR_PASSES = 4;

/** Throws a CollisionInputError (collisionInput.ts) for an input it cannot run on, as the
 * WebAssembly build does. */
export function pushOutReference(input: PushOutInput, settings: PushOutSettings = PUSH_OUT_DEFAULTS): PushOutResult {
  validatePushOutInput(input, settings);
  const { free, fixed, faces, adjacency, side } = input;
  const n = free.length / 3;
  const active = input.active ?? new Uint8Array(n).fill(1);
  const { offsets, neighbors } = adjacency;
  const grid = buildSurfaceGrid(fixed, faces, settings.cellSizeM, settings.marginM);
  const solid = solidContainment(fixed, input.solidFaces ?? faces, settings.containmentCellM);
  const x = Float64Array.from(free);
  const target = new Float64Array(3 * n);
  const violating = new Uint8Array(n);
  const depthOf = new Float64Array(n);
  const wasViolating = new Uint8Array(n);
  const weight = new Float64Array(n).fill(1);
  const hops = new Int32Array(n).fill(-1);
  const inCollisionSet = new Uint8Array(n);
  const diag = new Float64Array(n);
  const scratch = new Float64Array(3 * n);
  const residual = new Float64Array(3 * n);
  const laplace = new Float64Array(3 * n);
  const direction = new Float64Array(3 * n);
  const product = new Float64Array(3 * n);
  const point: SurfacePoint = { found: false, point: new Float64Array(3), normal: new Float64Array(3), distance: 0 };
  const clearance = newClearance();
  let checkList = Int32Array.from({ length: n }, (_, i) => i);
  const queue = new Int32Array(n);
  const stats: PushOutStats = { rounds: 0, initialViolations: 0, finalViolations: 0, projected: 0, anchored: 0, outside: 0, maxCollisionSet: 0 };

  const check = (list: Int32Array): void => {
    for (let k = 0; k < list.length; k++) {
      const i = list[k];
      violating[i] = 0;
      if (!active[i]) continue;
      const c = measureClearance(solid, grid, x[3 * i], x[3 * i + 1], x[3 * i + 2], side, settings.marginM, point, clearance);
      if (!c.found) continue;
      depthOf[i] = c.depth;
      if (c.depth >= settings.marginM - settings.toleranceM) continue;
      violating[i] = 1;
      // π(x): `marginM` past the closest point into the required side.
      const u = c.direction;
      target[3 * i] = point.point[0] + settings.marginM * u[0];
      target[3 * i + 1] = point.point[1] + settings.marginM * u[1];
      target[3 * i + 2] = point.point[2] + settings.marginM * u[2];
    }
  };

  /** (Lv)_i = v_i − mean of the neighbours, for the listed rows. */
  const applyLaplacian = (v: Float64Array, rows: Int32Array, rowCount: number, out: Float64Array): void => {
    for (let k = 0; k < rowCount; k++) {
      const i = rows[k];
      const begin = offsets[i], end = offsets[i + 1];
      let sx = 0, sy = 0, sz = 0;
      for (let e = begin; e < end; e++) {
        const j = 3 * neighbors[e];
        sx += v[j]; sy += v[j + 1]; sz += v[j + 2];
      }
      const inv = end > begin ? 1 / (end - begin) : 0;
      out[3 * i] = v[3 * i] - sx * inv;
      out[3 * i + 1] = v[3 * i + 1] - sy * inv;
      out[3 * i + 2] = v[3 * i + 2] - sz * inv;
    }
  };
  /** (Lᵀr)_j = r_j − Σ_{i∈N(j)} r_i / deg_i, for the unknowns; r is zero off the rows. */
  const applyTranspose = (r: Float64Array, unknowns: Int32Array, count: number, out: Float64Array): void => {
    for (let k = 0; k < count; k++) {
      const j = unknowns[k];
      let sx = 0, sy = 0, sz = 0;
      for (let e = offsets[j]; e < offsets[j + 1]; e++) {
        const i = neighbors[e];
        const inv = 1 / (offsets[i + 1] - offsets[i]);
        sx += r[3 * i] * inv; sy += r[3 * i + 1] * inv; sz += r[3 * i + 2] * inv;
      }
      out[3 * j] = r[3 * j] - sx;
      out[3 * j + 1] = r[3 * j + 1] - sy;
      out[3 * j + 2] = r[3 * j + 2] - sz;
    }
  };

  /** Appends v's unvisited neighbours to the queue, one hop further; returns the queue's length. */
  const enqueueNeighbours = (v: number, count: number): number => {
    for (let e = offsets[v]; e < offsets[v + 1]; e++) {
      const u = neighbors[e];
      if (hops[u] < 0) {
        hops[u] = hops[v] + 1;
        queue[count++] = u;
      }
    }
    return count;
  };

  for (let round = 0; ; round++) {
    check(checkList);
    let violators = 0;
    for (let i = 0; i < n; i++) if (violating[i]) queue[violators++] = i;
    if (round === 0) stats.initialViolations = violators;
    stats.finalViolations = violators;
    if (violators === 0) break;
    if (round === settings.maxRounds) {
      // Out of rounds: set the violators onto their targets and test them again, a few passes
      // (in a crease the new closest triangle can be another one).
      let left = violators;
      for (let pass = 0; pass < PROJECTION_PASSES && left > 0; pass++) {
        for (let k = 0; k < left; k++) {
          const i = queue[k];
          x[3 * i] = target[3 * i]; x[3 * i + 1] = target[3 * i + 1]; x[3 * i + 2] = target[3 * i + 2];
        }
        stats.projected += left;
        const list = queue.slice(0, left);
        check(list);
        left = 0;
        for (let k = 0; k < list.length; k++) if (violating[list[k]]) queue[left++] = list[k];
      }
      // Last resort, for a vertex that projection could not clear (in a crease of the fixed
      // layer the closest point jumps between sheets): candidates are its own partner vertex
      // on the fixed layer moved 1, 2, 4, 8 margins along its normal into the required side
      // (the layers share a topology: that is where the vertex sits when the tissue is
      // thinnest), then, where the fixed layer is folded and its normal misleads, the mean of
      // its clear neighbours (a few passes, so a cleared vertex helps the next). A candidate is
      // taken only when the winding test and the distance rank it above where the vertex is:
      // clear of the margin, else at least on the required side.
      const one = new Int32Array(1);
      const score = (i: number): number => (violating[i] === 0 ? 2 : depthOf[i] > 0 ? 1 : 0);
      /** Tries (cx, cy, cz) for vertex i; keeps it when it scores higher than the position now. */
      const tryCandidate = (i: number, cx: number, cy: number, cz: number): void => {
        const before = score(i);
        const px = x[3 * i], py = x[3 * i + 1], pz = x[3 * i + 2];
        x[3 * i] = cx; x[3 * i + 1] = cy; x[3 * i + 2] = cz;
        one[0] = i;
        check(one);
        if (score(i) > before) return;
        x[3 * i] = px; x[3 * i + 1] = py; x[3 * i + 2] = pz;
        check(one);
      };
      for (let k = 0; k < left; k++) {
        const i = queue[k];
        const nx = grid.normals[3 * i], ny = grid.normals[3 * i + 1], nz = grid.normals[3 * i + 2];
        if (nx === 0 && ny === 0 && nz === 0) continue;
        for (let step = 0; step < ANCHOR_STEPS && score(i) < 2; step++) {
          const m = -side * settings.marginM * (1 << step);
          tryCandidate(i, fixed[3 * i] + m * nx, fixed[3 * i + 1] + m * ny, fixed[3 * i + 2] + m * nz);
        }
      }
      for (let pass = 0; pass < NEIGHBOR_PASSES; pass++) {
        let kept = 0;
        for (let k = 0; k < left; k++) {
          const i = queue[k];
          if (score(i) < 2) {
            let sx = 0, sy = 0, sz = 0, count = 0;
            for (let e = offsets[i]; e < offsets[i + 1]; e++) {
              const j = neighbors[e];
              if (!active[j] || violating[j]) continue;
              sx += x[3 * j]; sy += x[3 * j + 1]; sz += x[3 * j + 2];
              count++;
            }
            if (count > 0) tryCandidate(i, sx / count, sy / count, sz / count);
          }
          if (score(i) === 2) stats.anchored++;
          else queue[kept++] = i;
        }
        left = kept;
      }
      // Still not clear: the position of the nearest clear vertex by hops, which the test
      // accepted already (two vertices then coincide; a handful at most, on folded skin).
      if (left > 0) {
        const seen = new Int32Array(n).fill(-1);
        const ring = new Int32Array(n);
        let kept = 0;
        for (let k = 0; k < left; k++) {
          const i = queue[k];
          let found = -1;
          let size = 1;
          ring[0] = i;
          seen[i] = k;
          for (let head = 0; head < size && found < 0; head++) {
            const v = ring[head];
            for (let e = offsets[v]; e < offsets[v + 1]; e++) {
              const j = neighbors[e];
              if (seen[j] === k) continue;
              seen[j] = k;
              if (active[j] && !violating[j]) {
                found = j;
                break;
              }
              ring[size++] = j;
            }
          }
          if (found >= 0) tryCandidate(i, x[3 * found], x[3 * found + 1], x[3 * found + 2]);
          if (score(i) === 2) stats.anchored++;
          else queue[kept++] = i;
        }
        left = kept;
      }
      stats.finalViolations = left;
      for (let k = 0; k < left; k++) if (depthOf[queue[k]] < 0) stats.outside++;
      break;
    }
    stats.rounds = round + 1;
    for (let k = 0; k < violators; k++) {
      const i = queue[k];
      if (wasViolating[i]) weight[i] += 1;
    }
    wasViolating.set(violating);

    // Hops from the violators: their rings up to COLLISION_HOPS join the collision set C, which
    // only grows over the rounds (the paper adds to C). A vertex pushed in one round and left
    // out of C in the next was pulled back toward its input by the closeness term and collided
    // again: the violators had oscillated for all ten rounds of the first version, and most
    // were left to the projection after them. With C kept, five rounds leave fewer (bench:
    // postprocess_steps_ms, push_out stats).
    let count = violators;
    for (let k = 0; k < count; k++) hops[queue[k]] = 0;
    for (let head = 0; head < count; head++) {
      const v = queue[head];
      inCollisionSet[v] = 1;
      if (hops[v] < COLLISION_HOPS) count = enqueueNeighbours(v, count);
    }
    for (let k = 0; k < count; k++) hops[queue[k]] = -1;
    // Hops from C: ≤ BAND_RINGS the band (unknowns held near the input), BAND_RINGS + 1 the
    // Laplacian rows that see an unknown. queue[0 .. count) in hop order, C first.
    count = 0;
    for (let i = 0; i < n; i++) {
      if (!inCollisionSet[i]) continue;
      hops[i] = 0;
      queue[count++] = i;
    }
    const collisionCount = count;
    let unknownCount = 0;
    for (let head = 0; head < count; head++) {
      const v = queue[head];
      if (hops[v] > BAND_RINGS) continue;
      unknownCount = head + 1;
      count = enqueueNeighbours(v, count);
    }
    const rowCount = count;
    stats.maxCollisionSet = Math.max(stats.maxCollisionSet, collisionCount);
    const rows = queue.slice(0, rowCount);

    // With δ̃ = L x (the current solution), the minimizer is x + u where
    // (LᵀL + D) u = D (t − x) over the unknowns (u = 0 elsewhere): solved by CG from u = 0,
    // one system per coordinate with the same matrix.
    const rr = [0, 0, 0];
    for (let k = 0; k < unknownCount; k++) {
      const i = rows[k];
      let d = 0;
      let tx = x[3 * i], ty = x[3 * i + 1], tz = x[3 * i + 2];
      if (violating[i]) {
        d = settings.collisionWeight * weight[i];
        tx = target[3 * i]; ty = target[3 * i + 1]; tz = target[3 * i + 2];
      } else if (!inCollisionSet[i]) {
        d = settings.closeWeight;
        tx = free[3 * i]; ty = free[3 * i + 1]; tz = free[3 * i + 2];
      }
      diag[i] = d;
      residual[3 * i] = d * (tx - x[3 * i]);
      residual[3 * i + 1] = d * (ty - x[3 * i + 1]);
      residual[3 * i + 2] = d * (tz - x[3 * i + 2]);
      for (let a = 0; a < 3; a++) {
        direction[3 * i + a] = residual[3 * i + a];
        rr[a] += residual[3 * i + a] * residual[3 * i + a];
      }
    }
    const bb = [rr[0], rr[1], rr[2]];
    for (let iteration = 0; iteration < settings.cgIterations; iteration++) {
      if (rr[0] <= settings.cgTolerance * bb[0] && rr[1] <= settings.cgTolerance * bb[1] && rr[2] <= settings.cgTolerance * bb[2]) break;
      // product = (LᵀL + D) direction; direction is zero off the unknowns.
      applyLaplacian(direction, rows, rowCount, laplace);
      applyTranspose(laplace, rows, unknownCount, product);
      const pap = [0, 0, 0];
      for (let k = 0; k < unknownCount; k++) {
        const i = rows[k];
        for (let a = 0; a < 3; a++) {
          product[3 * i + a] += diag[i] * direction[3 * i + a];
          pap[a] += direction[3 * i + a] * product[3 * i + a];
        }
      }
      for (let a = 0; a < 3; a++) {
        const alpha = pap[a] > 0 ? rr[a] / pap[a] : 0;
        let next = 0;
        for (let k = 0; k < unknownCount; k++) {
          const i = 3 * rows[k] + a;
          scratch[i] += alpha * direction[i];
          residual[i] -= alpha * product[i];
          next += residual[i] * residual[i];
        }
        const beta = rr[a] > 0 ? next / rr[a] : 0;
        for (let k = 0; k < unknownCount; k++) {
          const i = 3 * rows[k] + a;
          direction[i] = residual[i] + beta * direction[i];
        }
        rr[a] = next;
      }
    }
    for (let k = 0; k < unknownCount; k++) {
      const i = 3 * rows[k];
      x[i] += scratch[i]; x[i + 1] += scratch[i + 1]; x[i + 2] += scratch[i + 2];
    }
    for (let k = 0; k < rowCount; k++) {
      const i = rows[k];
      hops[i] = -1;
      for (let a = 0; a < 3; a++) {
        scratch[3 * i + a] = 0;
        direction[3 * i + a] = 0;
      }
    }
    checkList = rows.slice(0, unknownCount);
  }
  return { positions: Float32Array.from(x), stats };
}
