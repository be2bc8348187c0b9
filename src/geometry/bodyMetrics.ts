/** Height, enclosed volume, mass and BMI of a skin mesh (meters, kilograms). */
import { meters, type Meters } from './units';

/** Stature: the vertical extent of the skin (the rest pose stands upright, z up). */
export function standingHeight(skin: Float32Array): Meters {
  let low = Infinity;
  let high = -Infinity;
  for (let i = 2; i < skin.length; i += 3) {
    if (skin[i] < low) low = skin[i];
    if (skin[i] > high) high = skin[i];
  }
  return meters(high - low);
}

/** Volume enclosed by a triangle mesh (m^3), by the divergence theorem. Signed tetrahedra are
 * taken about the vertex centroid so that small holes (none expected) bias the result least. */
export function enclosedVolume(vertices: Float32Array, faces: Uint32Array | Int32Array): number {
  const n = vertices.length / 3;
  let cx = 0;
  let cy = 0;
  let cz = 0;
  for (let i = 0; i < vertices.length; i += 3) {
    cx += vertices[i];
    cy += vertices[i + 1];
    cz += vertices[i + 2];
  }
  cx /= n;
  cy /= n;
  cz /= n;
  let six = 0;
  for (let f = 0; f < faces.length; f += 3) {
    const a = 3 * faces[f];
    const b = 3 * faces[f + 1];
    const c = 3 * faces[f + 2];
    const ax = vertices[a] - cx, ay = vertices[a + 1] - cy, az = vertices[a + 2] - cz;
    const bx = vertices[b] - cx, by = vertices[b + 1] - cy, bz = vertices[b + 2] - cz;
    const qx = vertices[c] - cx, qy = vertices[c + 1] - cy, qz = vertices[c + 2] - cz;
    six += ax * (by * qz - bz * qy) - ay * (bx * qz - bz * qx) + az * (bx * qy - by * qx);
  }
  return Math.abs(six / 6);
}

export interface BodyComposition {
  heightM: Meters;
  volumeM3: number;
  massKg: number;
  bmi: number;
}

/** Mass from volume and a tissue density (kg/m^3), and the BMI (kg/m^2) of that mass. */
export function bodyComposition(skin: Float32Array, faces: Uint32Array | Int32Array,
  densityKgPerM3: number): BodyComposition {
  const heightM = standingHeight(skin);
  const volumeM3 = enclosedVolume(skin, faces);
  const massKg = volumeM3 * densityKgPerM3;
  return { heightM, volumeM3, massKg, bmi: massKg / (heightM * heightM) };
}
