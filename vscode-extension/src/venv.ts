// The private environment: a venv in the extension's global storage with the bundled wheel
// installed (pip takes the wheel's dependencies from the package index).
import * as fs from 'fs';
import * as path from 'path';
import { Runner } from './run';

export const MIN_PYTHON: [number, number] = [3, 11];

export function venvPython(dir: string, platform: NodeJS.Platform = process.platform): string {
  return platform === 'win32' ? path.join(dir, 'Scripts', 'python.exe') : path.join(dir, 'bin', 'python');
}

export interface BasePython {
  python: string[];
  version: string;
}

/** The first candidate that is a Python new enough to run the server and has `venv`. */
export async function findBasePython(
  runner: Runner,
  candidates: string[][],
): Promise<{ found?: BasePython; tried: string[] }> {
  const tried: string[] = [];
  const script = 'import sys, venv, ensurepip; print("%d.%d.%d" % sys.version_info[:3])';
  for (const python of candidates) {
    const r = await runner([...python, '-c', script], { timeoutMs: 20_000 });
    const version = r.stdout.trim();
    if (r.code !== 0 || !/^\d+\.\d+\.\d+$/.test(version)) {
      const why = r.error ?? (r.stderr.trim().split(/\r?\n/).pop() || `exit code ${r.code}`);
      tried.push(`${python.join(' ')}: ${why}`);
      continue;
    }
    const [major, minor] = version.split('.').map(Number);
    if (major < MIN_PYTHON[0] || (major === MIN_PYTHON[0] && minor < MIN_PYTHON[1])) {
      tried.push(`${python.join(' ')}: Python ${version} is older than ${MIN_PYTHON.join('.')}`);
      continue;
    }
    return { found: { python, version }, tried };
  }
  return { tried };
}

export function bundledWheel(extensionDir: string): string | undefined {
  const dir = path.join(extensionDir, 'bundled');
  if (!fs.existsSync(dir)) return undefined;
  const wheels = fs.readdirSync(dir).filter((f) => /^mgfe-.*\.whl$/.test(f)).sort();
  return wheels.length ? path.join(dir, wheels[wheels.length - 1]) : undefined;
}

export interface CreateOptions {
  base: string[];
  dir: string;
  wheel: string;
  /** Let the venv see the base interpreter's packages (pip then skips the dependencies it finds). */
  systemSitePackages?: boolean;
  log: (line: string) => void;
}

/** Creates (or repairs) the venv and installs the wheel; returns the venv's interpreter. */
export async function createPrivateEnvironment(runner: Runner, o: CreateOptions): Promise<string> {
  const python = venvPython(o.dir);
  const step = async (argv: string[], what: string, timeoutMs: number) => {
    o.log(`${what}: ${argv.join(' ')}`);
    const r = await runner(argv, { timeoutMs, log: o.log });
    if (r.code !== 0) {
      const tail = (r.error ?? r.stderr.trim().split(/\r?\n/).slice(-3).join(' ')) || `exit code ${r.code}`;
      throw new Error(`${what} failed: ${tail}`);
    }
  };
  if (!fs.existsSync(python)) {
    fs.mkdirSync(path.dirname(o.dir), { recursive: true });
    const venvArgs = ['-m', 'venv', ...(o.systemSitePackages ? ['--system-site-packages'] : []), o.dir];
    await step([...o.base, ...venvArgs], 'creating the environment', 120_000);
  }
  await step(
    [python, '-m', 'pip', 'install', '--disable-pip-version-check', '--no-input', '--upgrade', o.wheel],
    'installing mgfe',
    600_000,
  );
  return python;
}
