// The editor's rule selection and severities, applied to the diagnostics the server sends
// (on top of the project's mgfe.toml, which the server applies). Pure, unit-tested.
import { Level, RuleSettings } from './settings';

export interface Coded<S> {
  code?: string | number | { value: string | number };
  severity: S;
}

function codeOf(d: Coded<unknown>): string | undefined {
  const c = typeof d.code === 'object' && d.code !== null ? d.code.value : d.code;
  return c === undefined ? undefined : String(c);
}

/** The longest selector in `table` that `code` starts with ("ALL" matches every code). */
function longest(code: string, table: string[]): number {
  let best = -1;
  for (const sel of table) {
    if (sel === 'ALL' ? true : code.startsWith(sel)) best = Math.max(best, sel === 'ALL' ? 0 : sel.length);
  }
  return best;
}

/** Drops what the selection leaves out (the most specific selector wins; on a tie, ignore) and
 * sets the configured severities. Diagnostics without a code (a broken configuration) stay. */
export function applyRules<S>(diags: readonly Coded<S>[], rules: RuleSettings, severity: Record<Level, S>): Coded<S>[] {
  const out: Coded<S>[] = [];
  for (const d of diags) {
    const code = codeOf(d);
    if (code === undefined) {
      out.push(d);
      continue;
    }
    const ignored = longest(code, rules.ignore);
    if (rules.select) {
      const selected = longest(code, rules.select);
      if (selected < 0 || ignored >= selected) continue;
    } else if (ignored >= 0) continue;
    let level: Level | undefined;
    let len = -1;
    for (const [sel, lv] of Object.entries(rules.severity)) {
      const n = longest(code, [sel]);
      if (n > len) [len, level] = [n, lv];
    }
    if (level !== undefined) d.severity = severity[level];
    out.push(d);
  }
  return out;
}
