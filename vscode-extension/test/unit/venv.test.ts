// Finding a base Python for the private environment (fake interpreters).
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { findBasePython, venvPython } from '../../src/venv';
import { Runner } from '../../src/run';

const versions: Record<string, string | null> = { python3: '3.9.18', python: '3.12.1', py: null };
const runner: Runner = async (argv) => {
  const v = versions[argv[0]];
  if (v === undefined) return { code: null, stdout: '', stderr: '', error: `spawn ${argv[0]} ENOENT` };
  if (v === null) return { code: 1, stdout: '', stderr: "ModuleNotFoundError: No module named 'ensurepip'" };
  return { code: 0, stdout: `${v}\n`, stderr: '' };
};

test('the first Python new enough with venv is used; the others say why not', async () => {
  const r = await findBasePython(runner, [['missing'], ['py'], ['python3'], ['python']]);
  assert.deepEqual(r.found, { python: ['python'], version: '3.12.1' });
  assert.equal(r.tried.length, 3);
  assert.match(r.tried[0], /ENOENT/);
  assert.match(r.tried[1], /ensurepip/);
  assert.match(r.tried[2], /3\.9\.18 is older than 3\.11/);
});

test('no usable Python at all', async () => {
  const r = await findBasePython(runner, [['python3'], ['missing']]);
  assert.equal(r.found, undefined);
  assert.equal(r.tried.length, 2);
});

test('the venv interpreter path per platform', () => {
  assert.equal(venvPython('/s/venv', 'linux'), '/s/venv/bin/python');
  assert.match(venvPython('C:\\s\\venv', 'win32'), /Scripts[\\/]python\.exe$/);
});
