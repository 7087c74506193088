// The editor's rule selection on the server's diagnostics.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { applyRules, Coded } from '../../src/rules';

const SEV = { error: 0, warning: 1, info: 2, hint: 3 };
const diags = (): Coded<number>[] => [
  { code: 'MG201', severity: 0 },
  { code: 'MG406', severity: 3 },
  { code: { value: 'MG510' }, severity: 1 },
  { severity: 0 }, // a configuration error has no code
];
const codes = (ds: Coded<number>[]) => ds.map((d) => (typeof d.code === 'object' ? d.code.value : d.code));

test('no settings: everything passes unchanged', () => {
  const out = applyRules(diags(), { ignore: [], severity: {} }, SEV);
  assert.deepEqual(codes(out), ['MG201', 'MG406', 'MG510', undefined]);
});

test('ignore by prefix; select narrows; the more specific selector wins', () => {
  assert.deepEqual(codes(applyRules(diags(), { ignore: ['MG4', 'MG5'], severity: {} }, SEV)), ['MG201', undefined]);
  assert.deepEqual(codes(applyRules(diags(), { select: ['MG2'], ignore: [], severity: {} }, SEV)), ['MG201', undefined]);
  assert.deepEqual(codes(applyRules(diags(), { select: ['MG510'], ignore: ['MG5'], severity: {} }, SEV)), ['MG510', undefined]);
  assert.deepEqual(codes(applyRules(diags(), { select: ['MG'], ignore: ['MG'], severity: {} }, SEV)), [undefined]);
  assert.deepEqual(codes(applyRules(diags(), { select: ['ALL'], ignore: ['MG406'], severity: {} }, SEV)), ['MG201', 'MG510', undefined]);
});

test('severities: the longest matching code or prefix', () => {
  const out = applyRules(diags(), { ignore: [], severity: { MG: 'info', MG2: 'warning', MG201: 'hint' } }, SEV);
  assert.deepEqual(out.map((d) => d.severity), [3, 2, 2, 0]);
});
