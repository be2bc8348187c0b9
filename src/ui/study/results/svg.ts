/** Building SVG by hand: one element with its attributes, and the frame every plot shares
 * (axes with round ticks, axis titles), so each plot draws only its own marks. */
import { formatNumber } from '../../i18n';
import { linearScale, niceTicks, type Extent } from './plotScale';

const SVG_NS = 'http://www.w3.org/2000/svg';

export function svgElement<K extends keyof SVGElementTagNameMap>(tag: K, attributes: Record<string, string | number> = {}, text?: string): SVGElementTagNameMap[K] {
  const element = document.createElementNS(SVG_NS, tag);
  for (const [name, value] of Object.entries(attributes)) element.setAttribute(name, String(value));
  if (text !== undefined) element.textContent = text;
  return element;
}

/** Plot size in SVG units; the SVG scales to its box. */
export const PLOT_WIDTH = 520;
export const PLOT_HEIGHT = 300;
const MARGIN = { left: 60, right: 16, top: 14, bottom: 46 };
const INK = '#333';
const GRID = '#ddd';

export interface PlotFrame {
  svg: SVGSVGElement;
  x: (value: number) => number;
  y: (value: number) => number;
  /** The plotting area in SVG units. */
  left: number;
  right: number;
  top: number;
  bottom: number;
}

export interface FrameOptions {
  xDomain: Extent;
  yDomain: Extent;
  xTitle: string;
  yTitle: string;
  /** Tick labels of the y axis (default: the number itself). */
  yTickLabel?: (value: number) => string;
  /** The text alternative of the whole plot. */
  label: string;
}

/** An SVG with role="img" and its text alternative, axes, ticks and a light grid. */
export function plotFrame(options: FrameOptions): PlotFrame {
  const left = MARGIN.left;
  const right = PLOT_WIDTH - MARGIN.right;
  const top = MARGIN.top;
  const bottom = PLOT_HEIGHT - MARGIN.bottom;
  const svg = svgElement('svg', {
    viewBox: `0 0 ${PLOT_WIDTH} ${PLOT_HEIGHT}`, width: PLOT_WIDTH, height: PLOT_HEIGHT, style: 'max-width: 100%; height: auto',
    role: 'img', 'aria-label': options.label,
    class: 'results-plot', 'font-size': 12, 'font-family': 'system-ui, sans-serif',
  });
  // The marks inside are described by the label; screen readers skip them.
  const x = linearScale(options.xDomain, [left, right]);
  const y = linearScale(options.yDomain, [bottom, top]);
  const axes = svgElement('g', { 'aria-hidden': 'true' });
  for (const tick of niceTicks(options.xDomain[0], options.xDomain[1], 6)) {
    axes.append(
      svgElement('line', { x1: x(tick), x2: x(tick), y1: top, y2: bottom, stroke: GRID }),
      svgElement('line', { x1: x(tick), x2: x(tick), y1: bottom, y2: bottom + 5, stroke: INK }),
      svgElement('text', { x: x(tick), y: bottom + 18, 'text-anchor': 'middle', fill: INK }, formatNumber(tick, 2)),
    );
  }
  for (const tick of niceTicks(options.yDomain[0], options.yDomain[1], 4)) {
    axes.append(
      svgElement('line', { x1: left, x2: right, y1: y(tick), y2: y(tick), stroke: GRID }),
      svgElement('line', { x1: left - 5, x2: left, y1: y(tick), y2: y(tick), stroke: INK }),
      svgElement('text', { x: left - 8, y: y(tick) + 4, 'text-anchor': 'end', fill: INK }, options.yTickLabel?.(tick) ?? formatNumber(tick, 2)),
    );
  }
  axes.append(
    svgElement('line', { x1: left, x2: right, y1: bottom, y2: bottom, stroke: INK }),
    svgElement('line', { x1: left, x2: left, y1: top, y2: bottom, stroke: INK }),
    svgElement('text', { x: (left + right) / 2, y: PLOT_HEIGHT - 8, 'text-anchor': 'middle', fill: INK }, options.xTitle),
    svgElement('text', { x: 14, y: (top + bottom) / 2, 'text-anchor': 'middle', fill: INK, transform: `rotate(-90 14 ${(top + bottom) / 2})` }, options.yTitle),
  );
  svg.append(axes);
  return { svg, x, y, left, right, top, bottom };
}

/** A path through points, in SVG units rounded to 0.01. */
export function pathData(points: readonly (readonly [number, number])[]): string {
  return points.map(([px, py], i) => `${i === 0 ? 'M' : 'L'}${px.toFixed(2)} ${py.toFixed(2)}`).join(' ');
}
