/** README's figures block is what the reports give: a report rerun without `npm run figures`
 * (or a hand edit of the block) fails here. */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { END_MARKER, figuresTable, START_MARKER, withFiguresTable } from '../../scripts/figures-table.mjs';

const root = fileURLToPath(new URL('../../', import.meta.url));
const readme = readFileSync(`${root}README.md`, 'utf8');

describe('README figures block', () => {
  it('matches the table generated from the report files', () => {
    expect(readme).toContain(START_MARKER);
    expect(readme).toContain(END_MARKER);
    const block = readme.slice(readme.indexOf(START_MARKER) + START_MARKER.length, readme.indexOf(END_MARKER));
    expect(block.trim()).toBe(figuresTable(root));
  });

  it('rewrites only the text between the markers', () => {
    const text = `before\n${START_MARKER}\nold table\n${END_MARKER}\nafter\n`;
    expect(withFiguresTable(text, 'new table')).toBe(`before\n${START_MARKER}\nnew table\n${END_MARKER}\nafter\n`);
  });

  it('refuses a README without the markers', () => {
    expect(() => withFiguresTable('no block here', 'table')).toThrow(/figures:start/);
  });

  it('reads every figure from the reports (no blank or NaN cell)', () => {
    const rows = figuresTable(root).split('\n').filter((line) => line.startsWith('| ') && !line.startsWith('| figure'));
    expect(rows.length).toBeGreaterThan(10);
    for (const row of rows) {
      const [female, male] = row.split(' | ').slice(1, 3);
      expect(female).not.toMatch(/NaN|undefined|^$/);
      expect(male).not.toMatch(/NaN|undefined|^$/);
    }
  });
});
