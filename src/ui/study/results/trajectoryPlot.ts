/** The adjustment plot: each trial's dial position (% BMI) against time since the trial began
 * (s), drawn as steps since the dial holds its value between moves, with the true body at 0. */
import { formatNumber, t } from '../../i18n';
import type { AdjustmentTrial } from '../../../study/trialLog';
import { signed } from './format';
import { extentOf, padded } from './plotScale';
import { plotFrame, svgElement } from './svg';

/** Colour-blind-safe (Okabe–Ito), repeated past eight trials. */
const trialColours = ['#0072b2', '#e69f00', '#009e73', '#cc79a7', '#56b4e9', '#d55e00', '#f0e442', '#000000'];

function durationS(trial: AdjustmentTrial): number {
  return trial.trajectory.length === 0 ? 0 : trial.trajectory[trial.trajectory.length - 1].tMs / 1000;
}

/** The plot's text alternative. */
export function trajectoryLabel(trials: readonly AdjustmentTrial[]): string {
  const drawn = trials.filter((trial) => trial.trajectory.length > 0);
  if (drawn.length === 0) return t('results.plot.trajectoryEmpty');
  const finals = extentOf(drawn.map((trial) => trial.finalPct)) ?? [0, 0];
  return t('results.plot.trajectoryLabel', {
    count: drawn.length, seconds: formatNumber(Math.max(...drawn.map(durationS)), 1), low: signed(finals[0]), high: signed(finals[1]),
  });
}

/** A step path: the dial stays put between samples. */
function stepPath(points: readonly (readonly [number, number])[]): string {
  return points.map(([px, py], i) => (i === 0 ? `M${px.toFixed(2)} ${py.toFixed(2)}` : `H${px.toFixed(2)} V${py.toFixed(2)}`)).join(' ');
}

export function trajectoryPlot(trials: readonly AdjustmentTrial[]): SVGSVGElement {
  const drawn = trials.filter((trial) => trial.trajectory.length > 0);
  const values = drawn.flatMap((trial) => trial.trajectory.map((p) => p.valuePct));
  const yDomain = padded(extentOf([0, ...values]) ?? [-10, 10], 0.08, 5);
  const longest = Math.max(1, ...drawn.map(durationS));
  const frame = plotFrame({
    xDomain: [0, longest * 1.02], yDomain,
    xTitle: t('results.plot.timeAxis'), yTitle: t('results.plot.dialAxis'),
    label: trajectoryLabel(trials),
  });
  const { svg, x, y } = frame;
  const marks = svgElement('g', { 'aria-hidden': 'true' });
  svg.append(marks);
  marks.append(
    svgElement('line', { x1: frame.left, x2: frame.right, y1: y(0), y2: y(0), stroke: '#777', 'stroke-dasharray': '4 3' }),
    svgElement('text', { x: frame.right - 4, y: y(0) - 5, 'text-anchor': 'end', fill: '#555' }, t('results.plot.trueBody')),
  );
  drawn.forEach((trial, i) => {
    const colour = trialColours[i % trialColours.length];
    const points = trial.trajectory.map((p) => [x(p.tMs / 1000), y(p.valuePct)] as const);
    const line = svgElement('path', { d: stepPath(points), fill: 'none', stroke: colour, 'stroke-width': 1.8, class: 'trajectory' });
    line.append(svgElement('title', {}, t('results.plot.trajectoryTitle', {
      block: trial.blockIndex + 1, trial: trial.trialIndex + 1, start: signed(trial.trajectory[0].valuePct), end: signed(trial.finalPct), seconds: formatNumber(durationS(trial), 1),
    })));
    const [endX, endY] = points[points.length - 1];
    marks.append(line, svgElement('circle', { cx: endX.toFixed(2), cy: endY.toFixed(2), r: 3.5, fill: colour }));
  });
  return svg;
}
