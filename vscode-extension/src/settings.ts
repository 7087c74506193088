// The extension's settings, mapped to what the server reads (`initializationOptions`, the
// `mgfe` section of `workspace/configuration` and `workspace/didChangeConfiguration`; keys as
// in docs/server.md), and the rule selection the client applies to the diagnostics it shows.
// Pure: takes a getter, so it is unit-tested without VS Code. Anything malformed is dropped
// with a warning rather than sent on.

export interface Getter {
  get<T>(key: string): T | undefined;
}

export type Level = 'error' | 'warning' | 'info' | 'hint';
const LEVELS: readonly string[] = ['error', 'warning', 'info', 'hint'];
const SELECTOR = /^(ALL|MG[0-9]{0,3})$/;

export interface RuleSettings {
  select?: string[];
  ignore: string[];
  severity: Record<string, Level>;
}

/** What the server reads. */
export interface ServerSettings {
  /** Formatter options by the formatter's own names; only those the user set. */
  format: { indent?: number | 'tab'; width?: number; max_blank_lines?: number; normalize_numbers?: boolean };
  diagnosticDelay: number;
  /** The geometry checks (MG6xx) after a pause, and how long that pause is, in ms. */
  geometry: boolean;
  geometryDelay: number;
}

export interface Mapped {
  settings: ServerSettings;
  lint: RuleSettings;
  previewTolerance: number;
  warnings: string[];
}

function selectors(raw: unknown, key: string, warnings: string[]): string[] {
  if (!Array.isArray(raw)) return [];
  const out: string[] = [];
  for (const item of raw) {
    const code = typeof item === 'string' ? item.trim().toUpperCase() : '';
    if (SELECTOR.test(code)) out.push(code);
    else warnings.push(`${key}: ${JSON.stringify(item)} is not a rule code or prefix (like MG201 or MG2)`);
  }
  return out;
}

function intIn(raw: unknown, lo: number, hi: number): number | undefined {
  return typeof raw === 'number' && Number.isInteger(raw) && raw >= lo && raw <= hi ? raw : undefined;
}

export function mapSettings(cfg: Getter): Mapped {
  const warnings: string[] = [];
  const select = selectors(cfg.get('lint.select'), 'mgfe.lint.select', warnings);
  const ignore = selectors(cfg.get('lint.ignore'), 'mgfe.lint.ignore', warnings);
  const severity: Record<string, Level> = {};
  const rawSeverity = cfg.get<Record<string, unknown>>('lint.severity') ?? {};
  for (const [key, value] of Object.entries(typeof rawSeverity === 'object' ? rawSeverity : {})) {
    const code = key.trim().toUpperCase();
    const level = typeof value === 'string' ? value.trim().toLowerCase() : '';
    if (!SELECTOR.test(code)) warnings.push(`mgfe.lint.severity: ${JSON.stringify(key)} is not a rule code or prefix`);
    else if (!LEVELS.includes(level)) warnings.push(`mgfe.lint.severity.${key}: ${JSON.stringify(value)} is not one of ${LEVELS.join(', ')}`);
    else severity[code] = level as Level;
  }

  const format: ServerSettings['format'] = {};
  const indent = cfg.get<unknown>('format.indent');
  if (indent === 'tab' || intIn(indent, 0, 16) !== undefined) format.indent = indent as number | 'tab';
  else if (indent !== undefined && indent !== null) warnings.push(`mgfe.format.indent: ${JSON.stringify(indent)} is neither 0..16 nor "tab"`);
  const width = cfg.get<unknown>('format.width');
  if (intIn(width, 10, 10_000) !== undefined) format.width = width as number;
  else if (width !== undefined && width !== null) warnings.push(`mgfe.format.width: ${JSON.stringify(width)} is not an integer >= 10`);
  const blank = cfg.get<unknown>('format.maxBlankLines');
  if (intIn(blank, 0, 1000) !== undefined) format.max_blank_lines = blank as number;
  else if (blank !== undefined && blank !== null) warnings.push(`mgfe.format.maxBlankLines: ${JSON.stringify(blank)} is not an integer >= 0`);
  const norm = cfg.get<unknown>('format.normalizeNumbers');
  if (typeof norm === 'boolean') format.normalize_numbers = norm;

  const delay = intIn(cfg.get('diagnostics.delay'), 0, 5000) ?? 150;
  const rawGeometry = cfg.get<unknown>('geometry.enable');
  if (rawGeometry !== undefined && rawGeometry !== null && typeof rawGeometry !== 'boolean') {
    warnings.push(`mgfe.geometry.enable: ${JSON.stringify(rawGeometry)} is not true or false`);
  }
  const geometry = typeof rawGeometry === 'boolean' ? rawGeometry : true;
  const rawGeometryDelay = cfg.get<unknown>('geometry.delay');
  const geometryDelay = intIn(rawGeometryDelay, 0, 10_000) ?? 400;
  if (rawGeometryDelay !== undefined && rawGeometryDelay !== null && intIn(rawGeometryDelay, 0, 10_000) === undefined) {
    warnings.push(`mgfe.geometry.delay: ${JSON.stringify(rawGeometryDelay)} is not an integer from 0 to 10000`);
  }
  const tol = cfg.get<unknown>('preview.tolerance');
  const tolerancePx = typeof tol === 'number' && tol > 0 && tol <= 8 ? tol : 0.5;

  return {
    settings: { format, diagnosticDelay: delay, geometry, geometryDelay },
    lint: { ...(select.length ? { select } : {}), ignore, severity },
    previewTolerance: tolerancePx,
    warnings,
  };
}

/** Settings whose change needs a new server process rather than a configuration notification. */
// (mgfe.lint too: the server answers unchanged pulls by result id, so the client's filter
// would not see the diagnostics again until they change.)
export const RESTART_KEYS = ['mgfe.server.enable', 'mgfe.interpreter', 'mgfe.server.command', 'mgfe.server.args', 'mgfe.lint'];
