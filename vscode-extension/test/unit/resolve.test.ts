// The server lookup order, with a fake runner standing in for the interpreters.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { probeServer, resolveServer, ResolveInputs, SERVER_MODULE } from '../../src/resolve';
import { RunResult, Runner } from '../../src/run';

/** Interpreters that have mgfe answer `--version`; the others fail as Python would. */
function fakeRunner(withMgfe: string[], calls: string[][] = []): Runner {
  return async (argv) => {
    calls.push(argv);
    const ok = withMgfe.includes(argv[0]) && argv.includes(SERVER_MODULE);
    const r: RunResult = ok
      ? { code: 0, stdout: 'mgfe-lsp 0.1.0\n', stderr: '' }
      : { code: 1, stdout: '', stderr: `${argv[0]}: No module named mgfe_lsp\n` };
    return r;
  };
}

function inputs(over: Partial<ResolveInputs> = {}): ResolveInputs {
  return { command: [], interpreter: [], serverArgs: [], pythonExtension: async () => undefined, privatePython: undefined, ...over };
}

test('a configured command wins and is not probed', async () => {
  const calls: string[][] = [];
  const r = await resolveServer(inputs({ command: ['mgfe-lsp', '--log-level', 'INFO'], interpreter: ['/py'], serverArgs: ['-x'] }), fakeRunner([], calls));
  assert.equal(r.kind, 'found');
  assert.ok(r.kind === 'found');
  assert.deepEqual([r.server.command, ...r.server.args], ['mgfe-lsp', '--log-level', 'INFO', '-x']);
  assert.equal(r.server.source, 'command');
  assert.equal(calls.length, 0);
});

test('the configured interpreter comes next and runs the server module', async () => {
  const r = await resolveServer(inputs({ interpreter: ['/venv/bin/python', '-X', 'utf8'], serverArgs: ['--log-level', 'DEBUG'],
    pythonExtension: async () => ['/ext/python'] }), fakeRunner(['/venv/bin/python', '/ext/python']));
  assert.ok(r.kind === 'found');
  assert.equal(r.server.source, 'interpreter');
  assert.deepEqual([r.server.command, ...r.server.args], ['/venv/bin/python', '-X', 'utf8', '-m', SERVER_MODULE, '--log-level', 'DEBUG']);
  assert.equal(r.server.version, '0.1.0');
});

test('a configured interpreter without mgfe is an error, not a silent fallback', async () => {
  const r = await resolveServer(inputs({ interpreter: ['/usr/bin/python3'], pythonExtension: async () => ['/ext/python'],
    privatePython: '/private/bin/python' }), fakeRunner(['/ext/python', '/private/bin/python']));
  assert.equal(r.kind, 'broken');
  assert.ok(r.kind === 'broken');
  assert.match(r.detail, /No module named mgfe_lsp/);
});

test('then the Python extension environment, if mgfe is installed there', async () => {
  const r = await resolveServer(inputs({ pythonExtension: async () => ['/ext/python'], privatePython: '/private/bin/python' }),
    fakeRunner(['/ext/python', '/private/bin/python']));
  assert.ok(r.kind === 'found');
  assert.equal(r.server.source, 'python-extension');
});

test('an environment without mgfe is passed over for the private environment', async () => {
  const r = await resolveServer(inputs({ pythonExtension: async () => ['/ext/python'], privatePython: '/private/bin/python' }),
    fakeRunner(['/private/bin/python']));
  assert.ok(r.kind === 'found');
  assert.equal(r.server.source, 'private-environment');
  assert.deepEqual(r.server.python, ['/private/bin/python']);
  assert.equal(r.tried.length, 2);
  assert.match(r.tried[0], /Python extension environment \/ext\/python: .*No module named/);
});

test('nothing usable: the user is offered the set-up', async () => {
  const r = await resolveServer(inputs({ pythonExtension: async () => ['/ext/python'] }), fakeRunner([]));
  assert.equal(r.kind, 'none');
  assert.deepEqual(r.tried.map((t) => t.split(':')[0]), ['Python extension environment /ext/python', 'private environment']);
});

test('probe: a process that cannot start is reported with its reason', async () => {
  const p = await probeServer(async () => ({ code: null, stdout: '', stderr: '', error: 'spawn /nope ENOENT' }), ['/nope']);
  assert.equal(p.ok, false);
  assert.equal(p.detail, 'spawn /nope ENOENT');
});
