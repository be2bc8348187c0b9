#!/usr/bin/env node
/** Sums JUnit XML reports of the test suites into one closing line: "N passed, N failed".
 * Usage: junit-summary.mjs LABEL=FILE... ; a label whose file is missing counts one failure
 * (the suite crashed before reporting). Exits 1 if anything failed. */
import { existsSync, readFileSync } from 'node:fs';

let passed = 0;
let failed = 0;
let skipped = 0;
const lines = [];
for (const argument of process.argv.slice(2)) {
  const [label, file] = argument.split('=');
  if (!file || !existsSync(file)) {
    failed += 1;
    lines.push(`  ${label}: no report (suite did not run to the end): 1 failed`);
    continue;
  }
  const xml = readFileSync(file, 'utf8');
  let p = 0, f = 0, s = 0;
  for (const match of xml.matchAll(/<testcase\b[^>]*?(?:\/>|>([\s\S]*?)<\/testcase>)/g)) {
    const body = match[1] ?? '';
    if (/<(failure|error)\b/.test(body)) f++;
    else if (/<skipped\b/.test(body)) s++;
    else p++;
  }
  passed += p;
  failed += f;
  skipped += s;
  lines.push(`  ${label}: ${p} passed, ${f} failed${s ? `, ${s} skipped` : ''}`);
}
console.log(lines.join('\n'));
console.log(`${passed} passed, ${failed} failed${skipped ? ` (${skipped} skipped)` : ''}`);
process.exit(failed > 0 ? 1 : 0);
