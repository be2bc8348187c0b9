/** The readouts of the mesh now shown: height, the seven measurements, volume, mass and BMI.
 * Mass uses the state's density, so editing the density needs no new decode. */
import { formatFixed, t } from './i18n';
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

/** Sets an element's text by changing its text node in place (no node inserted, so no style
 * pass for a new node), and only when it changed. */
function setText(element: HTMLElement, text: string): void {
  const node = element.firstChild;
  if (node instanceof Text) {
    if (node.data !== text) node.data = text;
  } else {
    element.textContent = text;
  }
}

export function renderReadouts(list: HTMLElement, readouts: BodyReadouts): void {
  const rows: [string, string, string][] = [
    ['height', measurementLabel('height'), `${formatCm(readouts.heightCm)} cm`],
    ...Object.entries(readouts.measurementsCm).map(([name, cm]): [string, string, string] =>
      [name, measurementLabel(name), `${formatCm(cm)} cm`]),
    ['volume', t('body.volume'), `${formatFixed(readouts.volumeL, 1)} L`],
    ['mass', t('body.massAt', { density: formatFixed(readouts.densityKgPerM3, 0) }), `${formatFixed(readouts.massKg, 1)} kg`],
    ['bmi', t('body.bmi'), `${formatFixed(readouts.bmi, 1)} kg/m²`],
  ];
  // The rows are built once and then only their changed texts are set: every decode updates
  // the readouts, and rebuilding the list each time cost style, layout and paint of the panel.
  const keys = rows.map(([key]) => key).join(' ');
  if (list.dataset.rows !== keys) {
    list.replaceChildren(...rows.flatMap(([key]) => {
      const dt = document.createElement('dt');
      const dd = document.createElement('dd');
      dd.dataset.readout = key;
      return [dt, dd];
    }));
    list.dataset.rows = keys;
  }
  rows.forEach(([, label, value], i) => {
    const dt = list.children[2 * i] as HTMLElement;
    const dd = list.children[2 * i + 1] as HTMLElement;
    setText(dt, label);
    setText(dd, value);
  });
}
