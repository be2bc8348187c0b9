/** The readouts of the mesh now shown: height, the seven measurements, volume, mass and BMI.
 * Mass uses the state's density, so editing the density needs no new decode. */
import { formatCm, measurementLabel } from './labels';

export interface BodyReadouts {
  heightCm: number;
  measurementsCm: Record<string, number>;
  volumeL: number;
  massKg: number;
  bmi: number;
  densityKgPerM3: number;
}

export function computeReadouts(body: { heightM: number; volumeM3: number; measurements: Record<string, number> },
  densityKgPerM3: number): BodyReadouts {
  const massKg = body.volumeM3 * densityKgPerM3;
  const measurementsCm: Record<string, number> = {};
  for (const [name, value] of Object.entries(body.measurements)) measurementsCm[name] = value * 100;
  return { heightCm: body.heightM * 100, measurementsCm, volumeL: body.volumeM3 * 1000, massKg,
    bmi: massKg / (body.heightM * body.heightM), densityKgPerM3 };
}

export function renderReadouts(list: HTMLElement, readouts: BodyReadouts): void {
  const rows: [string, string, string][] = [
    ['height', 'Height', `${formatCm(readouts.heightCm)} cm`],
    ...Object.entries(readouts.measurementsCm).map(([name, cm]): [string, string, string] =>
      [name, measurementLabel(name), `${formatCm(cm)} cm`]),
    ['volume', 'Volume', `${readouts.volumeL.toFixed(1)} L`],
    ['mass', `Mass (at ${readouts.densityKgPerM3} kg/m³)`, `${readouts.massKg.toFixed(1)} kg`],
    ['bmi', 'BMI', `${readouts.bmi.toFixed(1)} kg/m²`],
  ];
  list.replaceChildren(...rows.flatMap(([key, label, value]) => {
    const dt = document.createElement('dt');
    dt.textContent = label;
    const dd = document.createElement('dd');
    dd.textContent = value;
    dd.dataset.readout = key;
    return [dt, dd];
  }));
}
