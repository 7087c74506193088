// Settings as the server receives them.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { Getter, mapSettings } from '../../src/settings';

const getter = (values: Record<string, unknown>): Getter => ({ get: <T>(key: string) => values[key] as T | undefined });

test('defaults: no selection, no format overrides, 150 ms, half a pixel', () => {
  const m = mapSettings(getter({}));
  assert.deepEqual(m.settings, { format: {}, diagnosticDelay: 150, geometry: true, geometryDelay: 400 });
  assert.deepEqual(m.lint, { ignore: [], severity: {} });
  assert.equal(m.previewTolerance, 0.5);
  assert.deepEqual(m.warnings, []);
});

test('rule selection and severities are normalised', () => {
  const m = mapSettings(getter({ 'lint.select': ['mg2', ' MG104 '], 'lint.ignore': ['MG5'], 'lint.severity': { mg406: 'Hint', MG2: 'warning' } }));
  assert.deepEqual(m.lint, { select: ['MG2', 'MG104'], ignore: ['MG5'], severity: { MG406: 'hint', MG2: 'warning' } });
});

test('malformed entries are dropped with a warning', () => {
  const m = mapSettings(getter({ 'lint.ignore': ['E501', 7], 'lint.severity': { MG201: 'fatal', nope: 'error' },
    'format.indent': 'four', 'format.width': 5, 'diagnostics.delay': -3, 'preview.tolerance': 0 }));
  assert.deepEqual(m.lint.ignore, []);
  assert.deepEqual(m.lint.severity, {});
  assert.deepEqual(m.settings.format, {});
  assert.equal(m.settings.diagnosticDelay, 150);
  assert.equal(m.previewTolerance, 0.5);
  assert.equal(m.warnings.length, 6);
});

test('formatter options use the formatter\'s own names; null means "the project decides"', () => {
  const m = mapSettings(getter({ 'format.indent': 'tab', 'format.width': 80, 'format.maxBlankLines': 0, 'format.normalizeNumbers': true, 'diagnostics.delay': 400, 'preview.tolerance': 1.5 }));
  assert.deepEqual(m.settings.format, { indent: 'tab', width: 80, max_blank_lines: 0, normalize_numbers: true });
  assert.equal(m.settings.diagnosticDelay, 400);
  assert.equal(m.previewTolerance, 1.5);
  const n = mapSettings(getter({ 'format.indent': null, 'format.width': null }));
  assert.deepEqual(n.settings.format, {});
  assert.deepEqual(n.warnings, []);
});

test('the geometry checks: on by default, off when asked, with their own delay', () => {
  const off = mapSettings(getter({ 'geometry.enable': false, 'geometry.delay': 1200 }));
  assert.equal(off.settings.geometry, false);
  assert.equal(off.settings.geometryDelay, 1200);
  assert.deepEqual(off.warnings, []);
  const bad = mapSettings(getter({ 'geometry.enable': 'no', 'geometry.delay': 20_000 }));
  assert.equal(bad.settings.geometry, true);
  assert.equal(bad.settings.geometryDelay, 400);
  assert.equal(bad.warnings.length, 2);
});
