/** The forced-choice plot: the share of "heavier" answers at each level (dot area by the number
 * of trials), the fitted psychometric function, and the PSE with its confidence interval. Its
 * text alternative states the PSE, its interval and the JND, or why nothing was fitted. */
import { formatNumber, t } from '../../i18n';
import { probabilityHeavier } from '../../../study/psychometric';
import type { ForcedChoiceCondition } from '../../../study/summary';
import { signed } from './format';
import { extentOf, padded } from './plotScale';
import { pathData, plotFrame, svgElement } from './svg';

const CURVE_SAMPLES = 160;
const MAX_RADIUS = 12;
const MIN_RADIUS = 3;
const FIT_COLOUR = '#1f5fa8';
const DOT_COLOUR = '#c2562b';

function failureReason(condition: ForcedChoiceCondition): string {
  const fit = condition.fit;
  return fit.ok ? '' : t(`results.failure.${fit.reason}`, { trials: fit.trials });
}

/** The plot's text alternative. */
export function psychometricLabel(condition: ForcedChoiceCondition): string {
  const { fit, levels } = condition;
  if (!fit.ok) return t('results.plot.psychometricFailedLabel', { levels: levels.length, trials: condition.answered, reason: failureReason(condition) });
  const common = { pse: signed(fit.pse), jnd: formatNumber(fit.jnd, 1), trials: fit.trials, levels: fit.levels };
  if (!fit.ci) return t('results.plot.psychometricLabelNoCi', common);
  return t('results.plot.psychometricLabel', {
    ...common, level: formatNumber(fit.ci.level * 100, 0), low: signed(fit.ci.pse[0]), high: signed(fit.ci.pse[1]),
  });
}

export function psychometricPlot(condition: ForcedChoiceCondition): SVGSVGElement {
  const { fit, levels } = condition;
  const pair = condition.stimulusAxis === 'midpoint';
  const marks = [...levels.map((l) => l.stimulusPct), ...(fit.ok ? [fit.pse, ...(fit.ci?.pse ?? [])] : [])];
  const xDomain = padded(extentOf(marks) ?? [-10, 10], 0.08, 5);
  const frame = plotFrame({
    xDomain, yDomain: [0, 1],
    xTitle: t(pair ? 'results.plot.midpointAxis' : 'results.plot.shownAxis'),
    yTitle: t(pair ? 'results.plot.thinnerChosenAxis' : 'results.plot.heavierAxis'),
    yTickLabel: (v) => formatNumber(v * 100, 0),
    label: psychometricLabel(condition),
  });
  const { svg, x, y } = frame;
  const marksGroup = svgElement('g', { 'aria-hidden': 'true' });
  svg.append(marksGroup);
  marksGroup.append(svgElement('line', { x1: frame.left, x2: frame.right, y1: y(0.5), y2: y(0.5), stroke: '#999', 'stroke-dasharray': '4 3' }));

  if (fit.ok) {
    const curve: [number, number][] = [];
    for (let i = 0; i <= CURVE_SAMPLES; i++) {
      const stimulus = xDomain[0] + ((xDomain[1] - xDomain[0]) * i) / CURVE_SAMPLES;
      curve.push([x(stimulus), y(probabilityHeavier(fit.shape, fit, stimulus))]);
    }
    marksGroup.append(svgElement('path', { d: pathData(curve), fill: 'none', stroke: FIT_COLOUR, 'stroke-width': 2, class: 'psychometric-curve' }));
    marksGroup.append(svgElement('line', {
      x1: x(fit.pse), x2: x(fit.pse), y1: frame.bottom, y2: frame.top, stroke: FIT_COLOUR, 'stroke-dasharray': '6 4', class: 'pse-line',
    }));
    if (fit.ci) {
      const [low, high] = fit.ci.pse.map(x);
      const bar = y(0.5);
      marksGroup.append(
        svgElement('line', { x1: low, x2: high, y1: bar, y2: bar, stroke: FIT_COLOUR, 'stroke-width': 4, class: 'pse-ci' }),
        svgElement('line', { x1: low, x2: low, y1: bar - 7, y2: bar + 7, stroke: FIT_COLOUR, 'stroke-width': 2 }),
        svgElement('line', { x1: high, x2: high, y1: bar - 7, y2: bar + 7, stroke: FIT_COLOUR, 'stroke-width': 2 }),
      );
    }
    marksGroup.append(svgElement('text', { x: x(fit.pse) + 4, y: frame.top + 12, fill: FIT_COLOUR }, `${t('results.plot.pse')} ${signed(fit.pse)}`));
  }

  const most = Math.max(1, ...levels.map((l) => l.n));
  for (const level of levels) {
    const radius = Math.max(MIN_RADIUS, MAX_RADIUS * Math.sqrt(level.n / most));
    const dot = svgElement('circle', {
      cx: x(level.stimulusPct), cy: y(level.heavier / level.n), r: radius.toFixed(2),
      fill: DOT_COLOUR, 'fill-opacity': 0.55, stroke: DOT_COLOUR, class: 'response-level',
    });
    dot.append(svgElement('title', {}, t(pair ? 'results.plot.pairLevelTitle' : 'results.plot.levelTitle', { level: signed(level.stimulusPct), heavier: level.heavier, n: level.n })));
    marksGroup.append(dot);
  }
  return svg;
}
