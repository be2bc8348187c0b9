/** The example scans listed in public/examples/examples.json (held-out test subjects with
 * 1 mm noise) for the "try an example" button. The list is read leniently: an array, or an
 * object with an `examples` array; each entry names its file and may give sex and units. */
import type { Sex } from '../model/bundleTypes';

export interface ExampleScan {
  file: string;
  label: string;
  sex: Sex | null;
  units: string | null;
}

export function parseExampleList(json: unknown): ExampleScan[] {
  const list = Array.isArray(json) ? json : (json as { examples?: unknown })?.examples;
  if (!Array.isArray(list)) return [];
  const out: ExampleScan[] = [];
  for (const entry of list) {
    if (typeof entry === 'string') {
      out.push({ file: entry, label: entry, sex: null, units: null });
      continue;
    }
    const e = entry as Record<string, unknown>;
    const file = [e.file, e.path, e.name].find((v): v is string => typeof v === 'string');
    if (!file) continue;
    const sex = e.sex === 'female' || e.sex === 'male' ? e.sex : null;
    const units = typeof e.units === 'string' ? e.units : typeof e.unit === 'string' ? e.unit : null;
    const label = typeof e.label === 'string' ? e.label : typeof e.description === 'string' ? e.description : file;
    out.push({ file, label, sex, units });
  }
  return out;
}
