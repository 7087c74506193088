#!/usr/bin/env bash
# Install code-server (real VS Code, served to a browser) from npm into a cache folder, once.
# Usage: install-code-server.sh CACHE_DIR   -> prints the path of the code-server launcher.
# 4.100.3 (VS Code 1.100.3) is the newest release that runs on Node 20. Its native modules are
# built with node-gyp against the system Node headers; ripgrep comes from the system instead of
# a GitHub download (the registry is the only network here).
set -euo pipefail
VERSION=4.100.3
cache=$(mkdir -p "$1" && cd "$1" && pwd)
dir=$cache/code-server-$VERSION
bin=$dir/node_modules/.bin/code-server
if [ -x "$bin" ] && "$bin" --version >/dev/null 2>&1; then
  echo "$bin"
  exit 0
fi
rg=$(command -v rg) || { echo "ripgrep (rg) is required" >&2; exit 1; }
scratch=$dir/scratch  # npm's TMPDIR, where vscode-ripgrep looks for its download cache
rm -rf "$dir" && mkdir -p "$scratch/vscode-ripgrep-cache-1.15.11"
tar czf "$scratch/vscode-ripgrep-cache-1.15.11/ripgrep-v13.0.0-10-x86_64-unknown-linux-musl.tar.gz" \
  -C "$(dirname "$rg")" rg
cd "$dir"
echo '{"name":"code-server-cache","private":true}' > package.json
export TMPDIR=$scratch HOME=$dir/home npm_config_nodedir=/usr npm_config_unsafe_perm=true \
  npm_config_yes=true npm_config_cache=$cache/npm
npm install --no-audit --no-fund --loglevel=error "code-server@$VERSION" >"$dir/install.log" 2>&1 \
  || { tail -40 "$dir/install.log" >&2; exit 1; }
"$bin" --version >/dev/null
echo "$bin"
