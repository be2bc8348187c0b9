/** What the worker derives from one decoder output: the two layers, their normals, the seven
 * measurements, the tapes and the body metrics. Pure, so node tests can run it too. */
import { bodyComposition } from './bodyMetrics';
import { measureLengths, measureTapes, type MeasurementDefinitions } from './measurements';
import { vertexNormals } from './normals';

export interface LayerTopology {
  vertexCount: number;
  faces: Uint32Array;
}

export interface LayeredBodyGeometry {
  skin: Float32Array;
  wrap: Float32Array;
  skinNormals: Float32Array;
  wrapNormals: Float32Array;
  measurements: Record<string, number>;
  heightM: number;
  volumeM3: number;
  /** Per circumference: the cut height and its closed hull polygon, flat xy (meters). */
  tapes: Record<string, { height: number; hull: Float32Array }>;
}

/** Splits decoder rows (skin rows first, then the wrap) and derives the rest. */
export function layeredBodyGeometry(decoded: Float32Array, topology: LayerTopology,
  definitions: MeasurementDefinitions): LayeredBodyGeometry {
  const n = 3 * topology.vertexCount;
  if (decoded.length < 2 * n) throw new Error(`decoder output has ${decoded.length / 3} rows, expected ${2 * topology.vertexCount}`);
  const skin = decoded.slice(0, n);
  const wrap = decoded.slice(n, 2 * n);
  const skinNormals = vertexNormals(skin, topology.faces);
  const wrapNormals = vertexNormals(wrap, topology.faces);
  const body = { skin, wrap };
  const measurements: Record<string, number> = measureLengths(body, definitions);
  const tapes: LayeredBodyGeometry['tapes'] = {};
  for (const [name, tape] of Object.entries(measureTapes(body, definitions))) {
    measurements[name] = tape.perimeter;
    tapes[name] = { height: tape.height, hull: Float32Array.from(tape.hull) };
  }
  const composition = bodyComposition(skin, topology.faces, 1);
  return { skin, wrap, skinNormals, wrapNormals, measurements, heightM: composition.heightM,
    volumeM3: composition.volumeM3, tapes };
}
