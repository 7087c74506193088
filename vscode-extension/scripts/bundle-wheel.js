// Build the project's wheel (the server) into bundled/, so the .vsix can set up a private
// environment without the package index having mgfe. Runs `pip wheel` on the repository root.
const { execFileSync } = require('child_process');
const fs = require('fs');
const path = require('path');

const root = path.resolve(__dirname, '..', '..');
const out = path.resolve(__dirname, '..', 'bundled');
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });
const python = process.env.PYTHON || (process.platform === 'win32' ? 'python' : 'python3');
execFileSync(python, ['-m', 'pip', 'wheel', '--no-deps', '--disable-pip-version-check', '-q', '-w', out, root], {
  stdio: ['ignore', 'inherit', 'inherit'],
});
const wheels = fs.readdirSync(out).filter((f) => /^mgfe-.*\.whl$/.test(f));
if (wheels.length !== 1) throw new Error(`expected one mgfe wheel in ${out}, found ${wheels.join(', ') || 'none'}`);
console.log(`bundled ${wheels[0]}`);
