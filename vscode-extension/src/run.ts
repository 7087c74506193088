// Running a child process to completion, with its output collected (no vscode API here, so the
// logic that uses it can be unit-tested under plain Node).
import { spawn } from 'child_process';

export interface RunResult {
  code: number | null;
  stdout: string;
  stderr: string;
  error?: string;
}

export type Runner = (argv: string[], opts?: { timeoutMs?: number; log?: (line: string) => void }) => Promise<RunResult>;

export const run: Runner = (argv, opts = {}) =>
  new Promise((resolve) => {
    const [cmd, ...args] = argv;
    let stdout = '';
    let stderr = '';
    let settled = false;
    const done = (r: RunResult) => {
      if (!settled) {
        settled = true;
        clearTimeout(timer);
        resolve(r);
      }
    };
    const child = spawn(cmd, args, { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, PYTHONUTF8: '1' } });
    const timer = setTimeout(() => {
      child.kill();
      done({ code: null, stdout, stderr, error: `timed out after ${opts.timeoutMs} ms` });
    }, opts.timeoutMs ?? 60_000);
    const feed = (chunk: Buffer, into: 'stdout' | 'stderr') => {
      const text = chunk.toString('utf8');
      if (into === 'stdout') stdout += text;
      else stderr += text;
      if (opts.log) for (const line of text.split(/\r?\n/)) if (line.trim()) opts.log(line);
    };
    child.stdout.on('data', (c: Buffer) => feed(c, 'stdout'));
    child.stderr.on('data', (c: Buffer) => feed(c, 'stderr'));
    child.on('error', (e) => done({ code: null, stdout, stderr, error: e.message }));
    child.on('close', (code) => done({ code, stdout, stderr }));
  });
