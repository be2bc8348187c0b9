/** No words for the user outside the catalogs: the app's TypeScript (src/ui) and the page's
 * HTML (web/index.html) are scanned for bare strings, every catalog key they name exists, and
 * the page's English markup is its catalog's English. The scanner itself is tested on
 * snippets, so that it is known to find what it looks for. */
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { catalogAreas, hasString, setLanguage, t } from '../../src/ui/i18n';
import { staticTextParams } from '../../src/ui/i18n/staticText';
import { isProse, keyLiterals, readHtml, scanHtml, scanTypeScript } from './i18nScan';

const sources = (dir: string): string[] => readdirSync(dir).flatMap((name) => {
  const path = join(dir, name);
  return statSync(path).isDirectory() ? sources(path) : path.endsWith('.ts') ? [path] : [];
});
const UI_SOURCES = sources('src/ui').filter((file) => !file.startsWith(join('src/ui/i18n/catalogs')));
const PAGE = readFileSync('web/index.html', 'utf8');
const AREAS = Object.keys(catalogAreas());

describe('the scanner', () => {
  it('finds bare strings in the sinks of TypeScript, and passes catalog strings, units and symbols', () => {
    const snippet = [
      "el.textContent = 'Loading the model';",
      "el.textContent = t('page.loadingModel');",
      'el.textContent = `${value} cm`;',
      "el.title = ok ? t('page.undo') : 'Undo the edit';",
      "button.setAttribute('aria-label', 'Close the message');",
      "button.setAttribute('data-view', 'front side');",
      'hub.notice([`The ${what} could not be read`]);',
      "this.showError(() => 'Cannot read ' + name);",
      "element('label', {}, input, ' Bones shown');",
      "element('span', { textContent: '0 mm' });",
      "element('p', { ariaLabel: 'Scan comparison' });",
      "const action = { get label() { return 'Undo (Ctrl+Z)'; } };",
      "row.textContent = `${more.hidden ? 'Show all' : 'Hide'} ${n}`;",
      "notes.push(`${what}: the density is not a number`);",
      "function describeStep(on: boolean): string { if (on) return 'skin clear of the skeleton'; return ''; }",
      "class Stale extends Error { constructor() { super('The fit was dropped'); } }",
      "ids.push('latent-3');",
      "const STEP_LABELS = { smooth: 'Smooth skin', stitch: 'scan.stepStitchHead', pairs: [['a', 'Edited person']] };",
      "const COLORS = { skin: [0.8, 0.6, 0.5], name: 'skin-color' };",
      "checkBodyState(candidate, latents, 'The state file');",
    ].join('\n');
    const found = scanTypeScript('snippet.ts', snippet);
    expect(found.map((f) => f.line)).toEqual([1, 4, 5, 7, 8, 9, 11, 12, 13, 13, 14, 15, 16, 18, 18, 20]);
    expect(found[0]).toMatchObject({ text: 'Loading the model', sink: 'textContent' });
    expect(found[2]).toMatchObject({ text: 'Close the message', sink: 'aria-label' });
  });

  it('finds text and labelling attributes without data-i18n in HTML', () => {
    const html = `<main><h2>Random body</h2><h2 data-i18n="body.randomBody">Random body</h2>
      <button aria-label="Close it" data-i18n="page.dismiss">Dismiss</button>
      <button data-i18n-attr="aria-label:page.dismissLabel" aria-label="Dismiss this message" data-i18n="page.dismiss">Dismiss</button>
      <select><option>OBJ</option><option value="a">1.5 σ</option></select>
      <label><input type="checkbox"> Bones</label><!-- a comment with words --></main>`;
    const found = scanHtml('snippet.html', html);
    expect(found.map((f) => f.text)).toEqual(['Random body', 'Bones', 'Close it']);
  });

  it('tells prose from units, numbers and symbols', () => {
    for (const text of ['cm', '0.75', '1.5 σ', '${…} kg/m³', ' · ', 'OBJ', '(${…})']) expect(isProse(text), text).toBe(false);
    for (const text of ['Bones', 'skin clear of the skeleton', 'Haut']) expect(isProse(text), text).toBe(true);
  });
});

describe('the sources', () => {
  it('src/ui writes no bare string to the page', () => {
    const found = UI_SOURCES.flatMap((file) => scanTypeScript(file, readFileSync(file, 'utf8')));
    expect(found.map((f) => `${f.file}:${f.line} ${f.sink}: ${f.text}`)).toEqual([]);
  });

  it('web/index.html has no text or labelling attribute outside the catalogs', () => {
    expect(scanHtml('web/index.html', PAGE).map((f) => `web/index.html:${f.line} ${f.sink}: ${f.text}`)).toEqual([]);
  });

  it('every catalog key named in src/ui and web/index.html exists', () => {
    const named = UI_SOURCES.flatMap((file) => keyLiterals(readFileSync(file, 'utf8'), AREAS).map((key) => `${file}: ${key}`));
    const { elements } = readHtml(PAGE);
    for (const e of elements) {
      if (e.attributes['data-i18n'] !== undefined) named.push(`web/index.html: ${e.attributes['data-i18n']}`);
      for (const pair of (e.attributes['data-i18n-attr'] ?? '').split(';').filter(Boolean)) named.push(`web/index.html: ${pair.split(':')[1]}`);
    }
    expect(named.length).toBeGreaterThan(100);
    expect(named.filter((entry) => !hasString(entry.split(': ')[1]))).toEqual([]);
  });

  it('the page\'s English markup is its catalog\'s English', () => {
    setLanguage('en');
    const { texts } = readHtml(PAGE);
    const drift = texts.filter(({ parent }) => parent?.attributes['data-i18n'] !== undefined).flatMap(({ text, parent }) => {
      const expected = t(parent!.attributes['data-i18n'], staticTextParams(parent!.attributes['data-i18n-value']));
      return text === expected ? [] : [`${parent!.attributes['data-i18n']}: "${text}" in the page, "${expected}" in the catalog`];
    });
    expect(drift).toEqual([]);
  });
});
