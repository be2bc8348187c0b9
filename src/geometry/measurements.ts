/** The seven measurements of the bundle (measurements.json), evaluated exactly as
 * training/data/measurements.py does, so the shared test vectors hold on both sides:
 * - a length is the sum of distances between ring centroids along a chain of the wrap,
 *   averaged over the chains (left and right);
 * - a circumference is the perimeter of the 2D convex hull of the points where the horizontal
 *   plane at the landmarks' mean height cuts the allowed triangles of the skin.
 * Vertex arrays are flat (3V) and in meters; computation is in float64. */
import { convexHull2D, polygonPerimeter } from './convexHull';
import { meters, type Meters } from './units';

export type Layer = 'skin' | 'wrap';

export interface LengthDefinition {
  layer: Layer;
  /** chains[c][r] = vertex indices of ring r of chain c. */
  chains: number[][][];
}

export interface CircumferenceDefinition {
  layer: Layer;
  landmarks: number[];
  /** Key into MeasurementDefinitions.triangleSets. */
  triangles: string;
}

export interface MeasurementDefinitions {
  names: string[];
  lengths: Record<string, LengthDefinition>;
  circumferences: Record<string, CircumferenceDefinition>;
  /** Flat vertex triples (3T) per named triangle set. */
  triangleSets: Record<string, Int32Array>;
}

/** The JSON shape of public/models/<sex>/measurements.json. */
export interface MeasurementDefinitionsJson {
  names: string[];
  units: 'meters';
  lengths: Record<string, LengthDefinition>;
  circumferences: Record<string, CircumferenceDefinition>;
  triangle_sets: Record<string, number[][]>;
}

export function parseMeasurementDefinitions(json: MeasurementDefinitionsJson): MeasurementDefinitions {
  const triangleSets: Record<string, Int32Array> = {};
  for (const [name, triangles] of Object.entries(json.triangle_sets)) {
    triangleSets[name] = Int32Array.from(triangles.flat());
  }
  return { names: json.names, lengths: json.lengths, circumferences: json.circumferences, triangleSets };
}

export interface LayeredVertices {
  skin: Float32Array;
  wrap: Float32Array;
}

/** Centroid of a ring of vertices (float64). */
function ringCentroid(points: Float32Array, ring: number[]): [number, number, number] {
  let x = 0;
  let y = 0;
  let z = 0;
  for (const v of ring) {
    x += points[3 * v];
    y += points[3 * v + 1];
    z += points[3 * v + 2];
  }
  return [x / ring.length, y / ring.length, z / ring.length];
}

export function chainLength(points: Float32Array, chain: number[][]): Meters {
  const centers = chain.map((ring) => ringCentroid(points, ring));
  let total = 0;
  for (let i = 1; i < centers.length; i++) {
    const [a, b] = [centers[i - 1], centers[i]];
    total += Math.hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  }
  return meters(total);
}

/** xy points where the triangles' edges cross the plane z = height (each edge of each
 * triangle, as in Python: shared edges give duplicate points, harmless for a hull). */
export function horizontalSection(points: Float32Array, triangles: Int32Array, height: number): Float64Array {
  const out: number[] = [];
  for (let f = 0; f < triangles.length; f += 3) {
    for (let e = 0; e < 3; e++) {
      const a = triangles[f + e];
      const b = triangles[f + ((e + 1) % 3)];
      const za = points[3 * a + 2] - height;
      const zb = points[3 * b + 2] - height;
      if (za < 0 === zb < 0) continue;
      const t = za / (za - zb);
      out.push(
        points[3 * a] + t * (points[3 * b] - points[3 * a]),
        points[3 * a + 1] + t * (points[3 * b + 1] - points[3 * a + 1]),
      );
    }
  }
  return Float64Array.from(out);
}

export function landmarkHeight(points: Float32Array, landmarks: number[]): number {
  let z = 0;
  for (const v of landmarks) z += points[3 * v + 2];
  return z / landmarks.length;
}

/** The tape of one circumference: its height and the hull polygon (flat xy). */
export interface Tape {
  height: Meters;
  hull: Float64Array;
  perimeter: Meters;
}

export function circumferenceTape(body: LayeredVertices, definition: CircumferenceDefinition,
  definitions: MeasurementDefinitions): Tape {
  const points = body[definition.layer];
  const height = landmarkHeight(points, definition.landmarks);
  const triangles = definitions.triangleSets[definition.triangles];
  if (!triangles) throw new Error(`unknown triangle set "${definition.triangles}"`);
  const section = horizontalSection(points, triangles, height);
  const hull = section.length >= 4 ? convexHull2D(section) : new Float64Array(0);
  return { height: meters(height), hull, perimeter: meters(hull.length >= 4 ? polygonPerimeter(hull) : 0) };
}

/** The length measurements (mean over each definition's chains), meters, keyed by name. */
export function measureLengths(body: LayeredVertices, definitions: MeasurementDefinitions): Record<string, Meters> {
  const values: Record<string, Meters> = {};
  for (const [name, definition] of Object.entries(definitions.lengths)) {
    const points = body[definition.layer];
    const lengths = definition.chains.map((chain) => chainLength(points, chain));
    values[name] = meters(lengths.reduce((s, v) => s + v, 0) / lengths.length);
  }
  return values;
}

/** The tape of every circumference, keyed by name. */
export function measureTapes(body: LayeredVertices, definitions: MeasurementDefinitions): Record<string, Tape> {
  const tapes: Record<string, Tape> = {};
  for (const [name, definition] of Object.entries(definitions.circumferences)) {
    tapes[name] = circumferenceTape(body, definition, definitions);
  }
  return tapes;
}

/** All measurements of one body, meters, keyed by name. */
export function measureBody(body: LayeredVertices, definitions: MeasurementDefinitions): Record<string, Meters> {
  const values = measureLengths(body, definitions);
  for (const [name, tape] of Object.entries(measureTapes(body, definitions))) values[name] = tape.perimeter;
  return values;
}
