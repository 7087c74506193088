// Tokenize scene files with the extension's grammars (the vscode-textmate engine VS Code uses)
// and print, per file, the scopes of each line's first word and every invalid token, as JSON.
// Usage: node tokenize.js FILE...   (the grammar follows the suffix, case-insensitively)
const fs = require('fs');
const path = require('path');
const vsctm = require('vscode-textmate');
const oniguruma = require('vscode-oniguruma');

const ext = path.resolve(__dirname, '..', '..');
const wasm = fs.readFileSync(require.resolve('vscode-oniguruma/release/onig.wasm')).buffer;
const onig = oniguruma.loadWASM(wasm).then(() => ({
  createOnigScanner: (p) => new oniguruma.OnigScanner(p),
  createOnigString: (s) => new oniguruma.OnigString(s),
}));
const registry = new vsctm.Registry({
  onigLib: onig,
  loadGrammar: async (scope) => {
    const file = path.join(ext, 'syntaxes', `${scope.replace('source.', '')}.tmLanguage.json`);
    return vsctm.parseRawGrammar(fs.readFileSync(file, 'utf8'), file);
  },
});

async function main() {
  const out = [];
  for (const file of process.argv.slice(2)) {
    const dialect = path.extname(file).toLowerCase() === '.mgfe' ? 'mgfe' : 'mgf';
    const grammar = await registry.loadGrammar(`source.${dialect}`);
    const lines = fs.readFileSync(file, 'latin1').split(/\r\n|\r|\n/);
    let stack = vsctm.INITIAL;
    const result = { file, dialect, lines: [] };
    lines.forEach((line, i) => {
      const r = grammar.tokenizeLine(line, stack);
      stack = r.ruleStack;
      const tokens = r.tokens.map((t) => ({ text: line.slice(t.startIndex, t.endIndex), scopes: t.scopes.slice(1) }))
        .filter((t) => t.text.trim());
      result.lines.push({ line: i + 1, text: line, tokens });
    });
    out.push(result);
  }
  process.stdout.write(JSON.stringify(out));
}
main().catch((e) => { console.error(e); process.exit(1); });
