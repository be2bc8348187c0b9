/** The clinician's results of a study session: who and what was measured, then one section per
 * condition with a table (every number with its unit) and a plot (the psychometric function
 * for forced choice, the dial trajectories for adjustment), each plot with a text alternative.
 * The participant never sees this view. */
import { formatNumber, t } from '../../i18n';
import type { AdjustmentCondition, ConditionSummary, ForcedChoiceCondition, SessionSummary } from '../../../study/summary';
import type { StudySession } from '../../../study/trialLog';
import { conditionName, kgm2, meanSd, pct, pctBmi, pctBmiSize, pxPerCm } from './format';
import { psychometricPlot } from './psychometricPlot';
import { trajectoryPlot } from './trajectoryPlot';

function element<K extends keyof HTMLElementTagNameMap>(tag: K, className?: string, text?: string): HTMLElementTagNameMap[K] {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text !== undefined) node.textContent = text;
  return node;
}

type Row = [quantity: string, value: string, key: string];

/** Ids stay unique when the view is shown more than once on a page. */
let mounted = 0;

function table(caption: string, rows: readonly Row[]): HTMLTableElement {
  const node = element('table', 'results-table');
  Object.assign(node.style, { borderCollapse: 'collapse', margin: '0.4rem 0' });
  const captionNode = element('caption', undefined, caption);
  Object.assign(captionNode.style, { textAlign: 'left', fontWeight: '600' });
  node.append(captionNode);
  const head = node.createTHead().insertRow();
  for (const title of [t('results.quantity'), t('results.value')]) {
    const cell = element('th', undefined, title);
    cell.scope = 'col';
    cell.style.textAlign = 'left';
    head.append(cell);
  }
  const body = node.createTBody();
  for (const [quantity, value, key] of rows) {
    const row = body.insertRow();
    row.dataset.row = key;
    const header = element('th', undefined, quantity);
    header.scope = 'row';
    const cell = element('td', undefined, value);
    for (const part of [header, cell]) Object.assign(part.style, { textAlign: 'left', padding: '0.2rem 1rem 0.2rem 0', borderTop: '1px solid #d9dde3' });
    row.append(header, cell);
  }
  return node;
}

function trialsRow(condition: ConditionSummary): Row {
  const total = condition.answered + condition.timedOut;
  const value = condition.timedOut > 0
    ? t('results.trialsTimedOut', { answered: condition.answered, total, timedOut: condition.timedOut })
    : t('results.trialsValue', { answered: condition.answered, total });
  return [t('results.row.trials'), value, 'trials'];
}

function adjustmentRows(condition: AdjustmentCondition, bmi: number | null): Row[] {
  const perceived = bmi === null ? t('results.needsBmi') : meanSd(condition.perceivedBmi, kgm2, kgm2);
  return [
    trialsRow(condition),
    [t('results.row.chosen'), meanSd(condition.chosenPct, (v) => pctBmi(v), (v) => pctBmiSize(v)), 'chosen'],
    [t('results.row.bpi'), meanSd(condition.bpi, (v) => pct(v), (v) => pct(v)), 'bpi'],
    [t('results.row.perceivedBmi'), perceived, 'perceived-bmi'],
    [t('results.participantBmi'), bmi === null ? t('results.notRecorded') : kgm2(bmi), 'participant-bmi'],
  ];
}

function forcedChoiceRows(condition: ForcedChoiceCondition): Row[] {
  const { fit } = condition;
  if (!fit.ok) {
    return [
      trialsRow(condition),
      [t('results.row.levels'), formatNumber(condition.levels.length, 0), 'levels'],
      [t('results.row.fit'), t('results.fitFailed', { reason: t(`results.failure.${fit.reason}`, { trials: fit.trials }) }), 'fit'],
    ];
  }
  const withCi = (value: string, ci: readonly [number, number] | undefined, unit: (v: number) => string): string => (ci && fit.ci
    ? t('results.withCi', { value, level: formatNumber(fit.ci.level * 100, 0), low: unit(ci[0]), high: unit(ci[1]) })
    : value);
  const shape = t(`results.shape.${fit.shape}`);
  return [
    trialsRow(condition),
    [t('results.row.pse'), withCi(pctBmi(fit.pse), fit.ci?.pse, (v) => pctBmi(v)), 'pse'],
    [t('results.row.jnd'), withCi(pctBmiSize(fit.jnd), fit.ci?.jnd, (v) => pctBmiSize(v)), 'jnd'],
    [t('results.row.lapse'), pct(fit.lapse * 100), 'lapse'],
    [t('results.row.levels'), formatNumber(fit.levels, 0), 'levels'],
    [t('results.row.fit'), t(fit.converged ? 'results.fitConverged' : 'results.fitNotConverged', { shape }), 'fit'],
  ];
}

function conditionSection(condition: ConditionSummary, summary: SessionSummary, headingId: string): HTMLElement {
  const name = conditionName(condition.key);
  const section = element('section', 'results-condition');
  section.dataset.kind = condition.kind;
  const heading = element('h3', undefined, name);
  heading.id = headingId;
  section.setAttribute('aria-labelledby', headingId);
  section.append(heading);
  if (condition.key.instruction !== null) section.append(element('p', 'results-instruction', t('results.instruction', { text: condition.key.instruction })));
  section.append(element('p', 'results-blocks', t('results.blocks', { list: condition.blocks.map((b) => formatNumber(b + 1, 0)).join(', ') })));

  const rows = condition.kind === 'adjustment' ? adjustmentRows(condition, summary.participantBmi) : forcedChoiceRows(condition);
  section.append(table(t('results.tableCaption', { condition: name }), rows));

  const figure = element('figure', 'results-figure');
  if (condition.kind === 'adjustment') {
    figure.append(trajectoryPlot(condition.trials));
  } else {
    figure.append(psychometricPlot(condition));
    const notes = [t('results.plot.markerNote')];
    if (condition.stimulusAxis === 'midpoint') notes.push(t('results.pairNote'));
    figure.append(element('figcaption', undefined, notes.join(' ')));
  }
  section.append(figure);
  return section;
}

/** Shows the session's results in `root` (replacing what it held) and returns the view. */
export function mountStudyResults(root: HTMLElement, session: StudySession, summary: SessionSummary): HTMLElement {
  const id = `study-results-${++mounted}`;
  const view = element('section', 'study-results');
  view.setAttribute('aria-labelledby', `${id}-title`);
  const title = element('h2', undefined, t('results.title'));
  title.id = `${id}-title`;
  view.append(title);

  const facts = element('dl', 'results-facts');
  const fact = (term: string, value: string, key: string): void => {
    const dt = element('dt', undefined, term);
    const dd = element('dd', undefined, value);
    dd.dataset.fact = key;
    facts.append(dt, dd);
  };
  fact(t('results.participant'), summary.participantCode, 'participant');
  fact(t('results.session'), summary.sessionId, 'session');
  fact(t('results.participantBmi'), summary.participantBmi === null ? t('results.notRecorded') : kgm2(summary.participantBmi), 'participant-bmi');
  fact(t('results.screen'), summary.displayPxPerCm === null ? t('results.notCalibrated') : pxPerCm(summary.displayPxPerCm), 'screen');
  view.append(facts);

  if (session.trials.length === 0) view.append(element('p', 'results-empty', t('results.noTrials')));
  summary.conditions.forEach((condition, i) => view.append(conditionSection(condition, summary, `${id}-condition-${i}`)));
  root.replaceChildren(view);
  return view;
}
