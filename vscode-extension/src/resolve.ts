// Which command starts the server, in the documented order:
//   1. the configured command (mgfe.server.command) or interpreter (mgfe.interpreter);
//   2. the Python extension's active environment, if mgfe is installed there;
//   3. the private environment in the extension's storage, once it has been set up.
// A configured interpreter that cannot run the server is an error, never a silent fallback:
// the user asked for it, so they must hear why it does not work.
import { Runner } from './run';

export const SERVER_MODULE = 'mgfe_lsp.server.app';

export type Source = 'command' | 'interpreter' | 'python-extension' | 'private-environment';

export interface ServerCommand {
  command: string;
  args: string[];
  source: Source;
  /** The interpreter (with its arguments), when the server runs as a Python module. */
  python?: string[];
  /** What `--version` printed, when probed. */
  version?: string;
}

export interface ResolveInputs {
  command: string[];
  interpreter: string[];
  serverArgs: string[];
  /** The Python extension's active interpreter, when that extension is there. */
  pythonExtension: () => Promise<string[] | undefined>;
  /** The private environment's interpreter, when it exists on disk. */
  privatePython: string | undefined;
}

export type Resolution =
  | { kind: 'found'; server: ServerCommand; tried: string[] }
  | { kind: 'broken'; source: Source; detail: string; tried: string[] }
  | { kind: 'none'; tried: string[] };

export interface Probe {
  ok: boolean;
  version?: string;
  detail: string;
}

/** Can `python` run the server? Asks it for its version (this also imports the server's dependencies). */
export async function probeServer(runner: Runner, python: string[]): Promise<Probe> {
  const r = await runner([...python, '-m', SERVER_MODULE, '--version'], { timeoutMs: 30_000 });
  const out = (r.stdout + r.stderr).trim();
  if (r.code === 0 && /mgfe-lsp\s+\S+/.test(out)) {
    return { ok: true, version: out.match(/mgfe-lsp\s+(\S+)/)![1], detail: out };
  }
  const last = out.split(/\r?\n/).filter((l) => l.trim()).pop();
  return { ok: false, detail: r.error ?? last ?? `exit code ${r.code}` };
}

function moduleCommand(python: string[], serverArgs: string[], source: Source, version?: string): ServerCommand {
  return { command: python[0], args: [...python.slice(1), '-m', SERVER_MODULE, ...serverArgs], source, python, version };
}

export async function resolveServer(inputs: ResolveInputs, runner: Runner): Promise<Resolution> {
  const tried: string[] = [];
  if (inputs.command.length > 0) {
    // A command is taken as given: it need not be Python at all (a wrapper, a tracer ...).
    tried.push(`mgfe.server.command: ${inputs.command.join(' ')}`);
    const [command, ...rest] = inputs.command;
    return { kind: 'found', server: { command, args: [...rest, ...inputs.serverArgs], source: 'command' }, tried };
  }
  if (inputs.interpreter.length > 0) {
    const p = await probeServer(runner, inputs.interpreter);
    tried.push(`mgfe.interpreter ${inputs.interpreter.join(' ')}: ${p.ok ? 'mgfe ' + p.version : p.detail}`);
    if (!p.ok) return { kind: 'broken', source: 'interpreter', detail: p.detail, tried };
    return { kind: 'found', server: moduleCommand(inputs.interpreter, inputs.serverArgs, 'interpreter', p.version), tried };
  }
  const envPython = await inputs.pythonExtension();
  if (envPython && envPython.length > 0) {
    const p = await probeServer(runner, envPython);
    tried.push(`Python extension environment ${envPython.join(' ')}: ${p.ok ? 'mgfe ' + p.version : p.detail}`);
    if (p.ok) return { kind: 'found', server: moduleCommand(envPython, inputs.serverArgs, 'python-extension', p.version), tried };
  } else {
    tried.push('Python extension: no active environment');
  }
  if (inputs.privatePython) {
    const p = await probeServer(runner, [inputs.privatePython]);
    tried.push(`private environment ${inputs.privatePython}: ${p.ok ? 'mgfe ' + p.version : p.detail}`);
    if (p.ok) return { kind: 'found', server: moduleCommand([inputs.privatePython], inputs.serverArgs, 'private-environment', p.version), tried };
  } else {
    tried.push('private environment: not set up');
  }
  return { kind: 'none', tried };
}
