/** Finds words written for the user outside the catalogs: string literals that reach the page
 * (text, labels, titles, messages) in the app's TypeScript, and text or labelling attributes in
 * the page's HTML without `data-i18n`. What is not prose passes: units, symbols, numbers, file
 * formats. Used by tests/unit/i18n-sources.test.ts, on the real sources and on snippets. */
import ts from 'typescript';

export interface BareString {
  /** Where: the file and its line (1-based). */
  file: string;
  line: number;
  /** The literal's text (placeholders of a template shown as ${…}). */
  text: string;
  /** What it was written to: a property, an attribute, a call. */
  sink: string;
}

/** Words that are no prose in either language: units, symbols' names, formats, initialisms. */
const NOT_PROSE = new Set(['cm', 'mm', 'kg', 'ms', 's', 'm', 'L', 'l', 'σ', 'OBJ', 'PLY', 'GLB', 'JSON', 'CSV', 'BMI', 'HTTP',
  'px', 'Hz', 'TailorMe']);

/** Whether a text holds a word meant for a reader (not only units, numbers, symbols). */
export function isProse(text: string): boolean {
  if (/^[a-z]+\.[\w.-]+$/.test(text)) return false; // a catalog key
  return (text.match(/\p{L}+/gu) ?? []).some((word) => word.length > 1 && !NOT_PROSE.has(word));
}

const TEXT_PROPERTIES = new Set(['textContent', 'innerText', 'innerHTML', 'outerHTML', 'title', 'ariaLabel', 'ariaValueText',
  'ariaDescription', 'ariaRoleDescription', 'placeholder', 'alt', 'label', 'note', 'text', 'message', 'problem']);
/** Lists of sentences for the user, by their names: what is pushed into them is shown. */
const SENTENCE_LISTS = /^(notes|sentences|parts|messages|lines|outside)$/;
/** Functions that word something for the user (describe…, say…): what they return is shown. */
const WORDING_FUNCTIONS = /^(describe|say|word|explain)/;
const TEXT_ATTRIBUTES = new Set(['aria-label', 'aria-valuetext', 'aria-description', 'aria-roledescription', 'title',
  'placeholder', 'alt']);
/** Calls whose arguments reach the user as they are. */
const MESSAGE_CALLS = new Set(['notice', 'fail', 'showError', 'setStatus', 'endScanMode', 'alert', 'confirm', 'prompt',
  'createTextNode', 'append', 'prepend', 'replaceChildren', 'insertAdjacentText', 'checkBodyState', 'checkDensity', 'setCheckedCode']);

const nameOf = (node: ts.Node): string | null => {
  if (ts.isIdentifier(node) || ts.isPrivateIdentifier(node)) return node.text;
  if (ts.isPropertyAccessExpression(node)) return node.name.text;
  if (ts.isElementAccessExpression(node) && ts.isStringLiteralLike(node.argumentExpression)) return node.argumentExpression.text;
  if (ts.isStringLiteralLike(node)) return node.text;
  return null;
};

/** The literal texts an expression may evaluate to, through conditionals, concatenation,
 * templates, arrays, callbacks and `.join` / `.map`; a call of `t` is translated and stops it. */
function literals(node: ts.Expression | ts.ConciseBody, out: { node: ts.Node; text: string }[]): void {
  if (ts.isStringLiteral(node) || ts.isNoSubstitutionTemplateLiteral(node)) out.push({ node, text: node.text });
  else if (ts.isTemplateExpression(node)) {
    out.push({ node, text: node.head.text + node.templateSpans.map((span) => '${…}' + span.literal.text).join('') });
    for (const span of node.templateSpans) literals(span.expression, out);
  } else if (ts.isParenthesizedExpression(node) || ts.isAsExpression(node) || ts.isNonNullExpression(node)
    || ts.isSpreadElement(node) || ts.isSatisfiesExpression(node)) literals(node.expression, out);
  else if (ts.isConditionalExpression(node)) {
    literals(node.whenTrue, out);
    literals(node.whenFalse, out);
  } else if (ts.isBinaryExpression(node)) {
    const op = node.operatorToken.kind;
    if (op === ts.SyntaxKind.PlusToken || op === ts.SyntaxKind.QuestionQuestionToken || op === ts.SyntaxKind.BarBarToken) {
      literals(node.left, out);
      literals(node.right, out);
    }
  } else if (ts.isArrayLiteralExpression(node)) node.elements.forEach((e) => literals(e, out));
  else if (ts.isArrowFunction(node) || ts.isFunctionExpression(node)) {
    if (ts.isBlock(node.body)) node.body.forEachChild(function visit(child) {
      if (ts.isReturnStatement(child) && child.expression) literals(child.expression, out);
      else if (!ts.isFunctionLike(child)) child.forEachChild(visit);
    });
    else literals(node.body, out);
  } else if (ts.isCallExpression(node)) {
    const callee = nameOf(node.expression);
    if (callee === 't') return;
    if (ts.isPropertyAccessExpression(node.expression) && ['join', 'map', 'concat', 'flatMap', 'filter'].includes(callee ?? '')) {
      literals(node.expression.expression, out);
      node.arguments.forEach((a) => (ts.isArrowFunction(a) || ts.isFunctionExpression(a)) && literals(a, out));
    }
  }
}

/** Bare user-visible strings in one TypeScript source. */
export function scanTypeScript(file: string, source: string): BareString[] {
  const sf = ts.createSourceFile(file, source, ts.ScriptTarget.Latest, true, ts.ScriptKind.TS);
  const found: BareString[] = [];
  const report = (expression: ts.Expression, sink: string, codes = false): void => {
    const out: { node: ts.Node; text: string }[] = [];
    literals(expression, out);
    for (const { node, text } of out) {
      if (!isProse(text) || (codes && /^[a-z][\w-]*$/.test(text))) continue;
      found.push({ file, line: sf.getLineAndCharacterOfPosition(node.getStart(sf)).line + 1, text, sink });
    }
  };
  const visit = (node: ts.Node): void => {
    // el.textContent = '…', el.title = '…'
    if (ts.isBinaryExpression(node) && node.operatorToken.kind === ts.SyntaxKind.EqualsToken) {
      const name = nameOf(node.left);
      if (name && TEXT_PROPERTIES.has(name) && !ts.isIdentifier(node.left)) report(node.right, name);
    }
    // { textContent: '…' } as element properties, { label: '…' } of an action
    if (ts.isPropertyAssignment(node)) {
      const name = nameOf(node.name);
      if (name && TEXT_PROPERTIES.has(name)) report(node.initializer, name);
    }
    if (ts.isGetAccessorDeclaration(node) && node.body) {
      const name = nameOf(node.name);
      if (name && TEXT_PROPERTIES.has(name)) {
        node.body.forEachChild(function visitReturn(child) {
          if (ts.isReturnStatement(child) && child.expression) report(child.expression, name);
          else child.forEachChild(visitReturn);
        });
      }
    }
    if (ts.isCallExpression(node) || ts.isNewExpression(node)) {
      const callee = nameOf(node.expression);
      const args = node.arguments ?? ts.factory.createNodeArray<ts.Expression>();
      // setAttribute('aria-label', '…')
      if (callee === 'setAttribute' && args.length >= 2 && ts.isStringLiteralLike(args[0]) && TEXT_ATTRIBUTES.has(args[0].text)) {
        report(args[1], args[0].text);
      }
      if (callee && MESSAGE_CALLS.has(callee)) args.forEach((a) => report(a, `${callee}()`));
      // element(tag, props, ...children): string children are text nodes
      if (callee === 'element') args.slice(2).forEach((a) => report(a, 'element() child'));
      // notes.push('…'), sentences.unshift(`…`)
      if ((callee === 'push' || callee === 'unshift') && ts.isPropertyAccessExpression(node.expression)
        && SENTENCE_LISTS.test(nameOf(node.expression.expression) ?? '')) args.forEach((a) => report(a, `${callee}()`));
    }
    // const STEP_LABELS = { smooth: 'Smooth skin' }: a module's table of words
    if (ts.isVariableDeclaration(node) && ts.isIdentifier(node.name) && /^[A-Z][A-Z0-9_]+$/.test(node.name.text) && node.initializer) {
      const table = node.initializer;
      const values = (e: ts.Expression): void => {
        if (ts.isObjectLiteralExpression(e)) e.properties.forEach((p) => ts.isPropertyAssignment(p) && values(p.initializer));
        else if (ts.isArrayLiteralExpression(e)) e.elements.forEach(values);
        else if (ts.isAsExpression(e) || ts.isSatisfiesExpression(e)) values(e.expression);
        else report(e, `${(node.name as ts.Identifier).text} table`, true); // a table's one-word lower-case values are codes
      };
      if (ts.isObjectLiteralExpression(table) || ts.isArrayLiteralExpression(table)) values(table);
    }
    // super('…') of an error class: its message is shown
    if (ts.isCallExpression(node) && node.expression.kind === ts.SyntaxKind.SuperKeyword) node.arguments.forEach((a) => report(a, 'super()'));
    if ((ts.isFunctionDeclaration(node) || ts.isMethodDeclaration(node)) && node.body && WORDING_FUNCTIONS.test(nameOf(node.name ?? node) ?? '')) {
      node.body.forEachChild(function visitReturn(child) {
        if (ts.isReturnStatement(child) && child.expression) report(child.expression, 'return');
        else if (!ts.isFunctionLike(child)) child.forEachChild(visitReturn);
      });
    }
    node.forEachChild(visit);
  };
  visit(sf);
  return found;
}

/** Catalog keys written as literals ('area.name' of a known area): each must exist. */
export function keyLiterals(source: string, areas: readonly string[]): string[] {
  const sf = ts.createSourceFile('keys.ts', source, ts.ScriptTarget.Latest, true, ts.ScriptKind.TS);
  const pattern = new RegExp(`^(${areas.join('|')})\\.[\\w.-]+$`);
  const keys: string[] = [];
  sf.forEachChild(function visit(node) {
    if (ts.isStringLiteralLike(node) && pattern.test(node.text)) keys.push(node.text);
    node.forEachChild(visit);
  });
  return keys;
}

const VOID_ELEMENTS = new Set(['area', 'base', 'br', 'col', 'embed', 'hr', 'img', 'input', 'link', 'meta', 'source', 'track', 'wbr']);
const HTML_ATTRIBUTES = new Set(['aria-label', 'aria-valuetext', 'aria-description', 'title', 'placeholder', 'alt']);

export interface HtmlElementText {
  tag: string;
  attributes: Record<string, string>;
  line: number;
}

function parseAttributes(text: string): Record<string, string> {
  const attributes: Record<string, string> = {};
  for (const match of text.matchAll(/([^\s=/>]+)(?:\s*=\s*(?:"([^"]*)"|'([^']*)'|([^\s>]+)))?/g)) {
    attributes[match[1].toLowerCase()] = match[2] ?? match[3] ?? match[4] ?? '';
  }
  return attributes;
}

/** The page's markup as text nodes with their parent element, and elements with attributes. */
export function readHtml(html: string): { texts: { text: string; parent: HtmlElementText | null; line: number }[]; elements: HtmlElementText[] } {
  const lineAt = (index: number): number => html.slice(0, index).split('\n').length;
  const blanked = html.replace(/<!--[\s\S]*?-->|<(script|style)\b[\s\S]*?<\/\1>/gi, (m) => m.replace(/[^\n]/g, ' '));
  const stack: HtmlElementText[] = [];
  const texts: { text: string; parent: HtmlElementText | null; line: number }[] = [];
  const elements: HtmlElementText[] = [];
  let last = 0;
  for (const match of blanked.matchAll(/<(\/?)([a-zA-Z][\w-]*)([^>]*)>|<![^>]*>/g)) {
    const between = blanked.slice(last, match.index);
    if (between.trim() !== '') texts.push({ text: between.trim().replace(/\s+/g, ' '), parent: stack.at(-1) ?? null, line: lineAt(last) });
    last = match.index + match[0].length;
    if (!match[2]) continue;
    const tag = match[2].toLowerCase();
    if (match[1]) {
      const at = stack.map((e) => e.tag).lastIndexOf(tag);
      if (at >= 0) stack.length = at;
      continue;
    }
    const element = { tag, attributes: parseAttributes(match[3]), line: lineAt(match.index) };
    elements.push(element);
    if (!VOID_ELEMENTS.has(tag) && !match[3].trimEnd().endsWith('/')) stack.push(element);
  }
  return { texts, elements };
}

/** Bare words in the page's HTML: text whose parent has no `data-i18n`, and labelling
 * attributes not listed in the element's `data-i18n-attr`. */
export function scanHtml(file: string, html: string): BareString[] {
  const { texts, elements } = readHtml(html);
  const found: BareString[] = [];
  for (const { text, parent, line } of texts) {
    if (isProse(text) && parent?.attributes['data-i18n'] === undefined) found.push({ file, line, text, sink: `<${parent?.tag ?? 'document'}> text` });
  }
  for (const element of elements) {
    const translated = (element.attributes['data-i18n-attr'] ?? '').split(';').map((pair) => pair.split(':')[0].trim());
    for (const [name, value] of Object.entries(element.attributes)) {
      if (HTML_ATTRIBUTES.has(name) && isProse(value) && !translated.includes(name)) {
        found.push({ file, line: element.line, text: value, sink: `<${element.tag} ${name}>` });
      }
    }
  }
  return found;
}
