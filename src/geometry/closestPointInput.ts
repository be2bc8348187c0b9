/** What the closest-point search accepts (src/geometry/closestPoint.ts and its WebAssembly build,
 * src/wasm/closestPointWasm.ts): both call these checks before any work, so both refuse the same
 * input with the same words, and the WebAssembly module never sizes a buffer from an input it
 * could not hold. Each refusal names the problem and, where there is one, the offending entry. */

/** An input the closest-point search refuses; the message says what is wrong. */
export class ClosestPointInputError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'ClosestPointInputError';
  }
}

/** Twice the raw readers' limit of 2,000,000 vertices, and the STL reader's 4M triangles. */
export const MAX_INDEXED_ITEMS = 1 << 22;
/** Queries per call: a raw scan against the model (2M) with room to spare. */
export const MAX_QUERIES = 1 << 22;

function checkCoordinates(positions: Float32Array, what: string, noun: string): void {
  if (positions.length % 3 !== 0) {
    throw new ClosestPointInputError(`${what}: ${positions.length} coordinates is not a whole number of ${noun}s (3 per ${noun})`);
  }
  for (let i = 0; i < positions.length; i++) {
    if (!Number.isFinite(positions[i])) {
      throw new ClosestPointInputError(`${what}: ${noun} ${Math.floor(i / 3)} has a coordinate that is not a finite number`);
    }
  }
}

/** A point set to index: a non-empty list of finite xyz triples. */
export function checkIndexedPoints(positions: Float32Array): void {
  const what = 'the points to search';
  if (positions.length === 0) throw new ClosestPointInputError(`${what}: there are none, so there is nothing to find a closest point in`);
  checkCoordinates(positions, what, 'point');
  if (positions.length / 3 > MAX_INDEXED_ITEMS) {
    throw new ClosestPointInputError(`${what}: ${positions.length / 3} points is more than the ${MAX_INDEXED_ITEMS} the search holds`);
  }
}

/** A triangle mesh to index: finite vertices and a non-empty list of triangles over them. */
export function checkIndexedMesh(positions: Float32Array, faces: Uint32Array): void {
  const what = 'the mesh to search';
  if (faces.length === 0) throw new ClosestPointInputError(`${what}: it has no triangles, so there is no surface to find a closest point on`);
  if (faces.length % 3 !== 0) {
    throw new ClosestPointInputError(`${what}: ${faces.length} corner indices is not a whole number of triangles (3 per triangle)`);
  }
  if (positions.length === 0) throw new ClosestPointInputError(`${what}: it has no vertices`);
  checkCoordinates(positions, what, 'vertex');
  const vertexCount = positions.length / 3;
  if (vertexCount > MAX_INDEXED_ITEMS || faces.length / 3 > MAX_INDEXED_ITEMS) {
    throw new ClosestPointInputError(`${what}: more than ${MAX_INDEXED_ITEMS} vertices or triangles is more than the search holds`);
  }
  for (let i = 0; i < faces.length; i++) {
    if (faces[i] >= vertexCount) {
      throw new ClosestPointInputError(`${what}: triangle ${Math.floor(i / 3)} names vertex ${faces[i]}, but there are only ${vertexCount} vertices`);
    }
  }
}

/** The points to find closest points for, and the largest distance that still counts. */
export function checkQueries(queries: Float32Array, maxDistance: number): void {
  const what = 'the query points';
  checkCoordinates(queries, what, 'point');
  if (queries.length / 3 > MAX_QUERIES) {
    throw new ClosestPointInputError(`${what}: ${queries.length / 3} points is more than the ${MAX_QUERIES} one call takes`);
  }
  if (Number.isNaN(maxDistance) || maxDistance < 0) {
    throw new ClosestPointInputError(`the maximum distance must be a distance of 0 m or more (or Infinity for none), not ${maxDistance}`);
  }
}
