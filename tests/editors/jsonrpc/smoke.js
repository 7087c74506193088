// Smoke test of mgfe-lsp's byte stream with vscode-jsonrpc (what VS Code's client reads):
// initialize, open a scene, wait for its diagnostics, hover, shut down.
// Usage: node smoke.js FILE LINE COL -- SERVER-COMMAND...
// Prints JSON lines ({"diagnostics": [...]}, {"hover": ...}) then OK; exits 1 on any reader or
// protocol error (a stray byte on the server's stdout is one) or after a timeout.
"use strict";
const cp = require("child_process");
const fs = require("fs");
const path = require("path");
const url = require("url");
const rpc = require("vscode-jsonrpc/node");

const sep = process.argv.indexOf("--");
const [file, line, col] = process.argv.slice(2, sep);
const cmd = process.argv.slice(sep + 1);
const timeoutMs = Number(process.env.LSP_TIMEOUT_MS || 20000);

function fail(message) {
  console.log("ERROR: " + message);
  process.exit(1);
}

const server = cp.spawn(cmd[0], cmd.slice(1), { stdio: ["pipe", "pipe", "inherit"] });
server.on("error", (e) => fail("cannot start the server: " + e.message));
const conn = rpc.createMessageConnection(
  new rpc.StreamMessageReader(server.stdout),
  new rpc.StreamMessageWriter(server.stdin),
);
conn.onError(([error]) => fail("connection error: " + error.message));
const closeWatch = conn.onClose(() => fail("connection closed"));
setTimeout(() => fail("timed out"), timeoutMs).unref();

const uri = url.pathToFileURL(path.resolve(file)).href;
const gotDiagnostics = new Promise((resolve) => {
  conn.onNotification("textDocument/publishDiagnostics", (p) => {
    if (p.uri === uri) resolve(p.diagnostics);
  });
});
conn.onRequest("client/registerCapability", () => null);
conn.onRequest("workspace/configuration", (p) => p.items.map(() => null));
conn.onNotification("window/logMessage", () => {});
conn.listen();

(async () => {
  await conn.sendRequest("initialize", {
    processId: process.pid,
    rootUri: null,
    capabilities: { textDocument: { hover: { contentFormat: ["markdown"] } } },
  });
  await conn.sendNotification("initialized", {});
  await conn.sendNotification("textDocument/didOpen", {
    textDocument: { uri, languageId: "mgf", version: 1, text: fs.readFileSync(file, "utf8") },
  });
  const diagnostics = await gotDiagnostics;
  console.log(JSON.stringify({ diagnostics: diagnostics.map((d) => ({ line: d.range.start.line, code: d.code })) }));
  const hover = await conn.sendRequest("textDocument/hover", {
    textDocument: { uri },
    position: { line: Number(line), character: Number(col) },
  });
  console.log(JSON.stringify({ hover: hover && hover.contents.value }));
  await conn.sendRequest("shutdown");
  closeWatch.dispose();  // from here on the server is meant to go
  const t0 = Date.now();
  const exited = new Promise((resolve) => server.on("exit", resolve));
  await conn.sendNotification("exit");
  const code = await exited;
  console.log(JSON.stringify({ exit: code, exitMs: Date.now() - t0 }));
  console.log("OK");
  process.exit(0);
})().catch((e) => fail(e.message));
