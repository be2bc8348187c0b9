/** What the worker derives from one decoder output: the two layers, their normals, the seven
 * measurements, the tapes and the body metrics. Pure, so node tests can run it too. */
import { bodyComposition } from './bodyMetrics';
import { measureLengths, measureTapes, type MeasurementDefinitions } from './measurements';
import { vertexNormals } from './normals';

export interface LayerTopology {
  vertexCount: number;
  faces: Uint32Array;
}

/** What the readouts show of a body: the seven measurements (m), height, volume, the tapes. */
export interface BodyReadings {
  measurements: Record<string, number>;
  heightM: number;
  volumeM3: number;
  /** Per circumference: the cut height and its closed hull polygon, flat xy (meters). */
  tapes: Record<string, { height: number; hull: Float32Array }>;
}

export interface LayeredBodyGeometry extends BodyReadings {
  skin: Float32Array;
  wrap: Float32Array;
  skinNormals: Float32Array;
  wrapNormals: Float32Array;
}

/** Splits decoder rows (skin rows first, then the wrap) and derives the rest. */
export function layeredBodyGeometry(decoded: Float32Array, topology: LayerTopology,
  definitions: MeasurementDefinitions): LayeredBodyGeometry {
  const n = 3 * topology.vertexCount;
  if (decoded.length < 2 * n) throw new Error(`decoder output has ${decoded.length / 3} rows, expected ${2 * topology.vertexCount}`);
  return layersGeometry(decoded.slice(0, n), decoded.slice(n, 2 * n), topology, definitions);
}

/** The two layers (owned by the result: no copies) with their normals, measurements and tapes. */
export function layersGeometry(skin: Float32Array, wrap: Float32Array, topology: LayerTopology,
  definitions: MeasurementDefinitions): LayeredBodyGeometry {
  const n = 3 * topology.vertexCount;
  if (skin.length !== n || wrap.length !== n) {
    throw new Error(`layers of ${skin.length / 3} and ${wrap.length / 3} vertices, expected ${topology.vertexCount}`);
  }
  const skinNormals = vertexNormals(skin, topology.faces);
  const wrapNormals = vertexNormals(wrap, topology.faces);
  return { skin, wrap, skinNormals, wrapNormals, ...bodyReadings(skin, wrap, topology, definitions) };
}

/** The readings of two layers (measurements on the skin and the wrap, height and volume of the skin). */
export function bodyReadings(skin: Float32Array, wrap: Float32Array, topology: LayerTopology,
  definitions: MeasurementDefinitions): BodyReadings {
  const body = { skin, wrap };
  const measurements: Record<string, number> = measureLengths(body, definitions);
  const tapes: BodyReadings['tapes'] = {};
  for (const [name, tape] of Object.entries(measureTapes(body, definitions))) {
    measurements[name] = tape.perimeter;
    tapes[name] = { height: tape.height, hull: Float32Array.from(tape.hull) };
  }
  const composition = bodyComposition(skin, topology.faces, 1);
  return { measurements, heightM: composition.heightM, volumeM3: composition.volumeM3, tapes };
}
