"""Edit-storm soak of the language server over real stdio JSON-RPC (no mocks).

    python3 tests/soak/soak.py --minutes 10          # the long version
    python3 tests/soak/soak.py --steps 300            # what CI runs (through test_soak.py)

A real `mgfe-lsp` process gets one scene with hundreds of findings, then thousands of random
edits (typing, deletions, word replacements, undos, large pastes) with hovers, completions,
formatting and previews (`mgfe/preview`, when the server offers it) interleaved, most without
waiting for the answer before the next edit, as an editor does. The server's memory is
sampled throughout. At the end the text is saved and the last published diagnostics, once the
geometry pass that follows the pause has published, must equal a fresh `mgfe-lint --format
json` of the same file. Prints a JSON summary; exit status 1 when a property failed.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(REPO / "tests" / "fuzz"))

import scenes  # noqa: E402


class Client:
    """A minimal LSP client: Content-Length framing, requests with ids, notifications."""

    def __init__(self, cwd: Path) -> None:
        env = {**os.environ, "PYTHONPATH": str(REPO)}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "mgfe_lsp.server.app"], cwd=cwd, env=env,
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        )  # fmt: skip
        self.next_id = 0
        self.lock = threading.Condition()
        self.results: dict[int, Any] = {}
        self.diagnostics: dict[str, dict] = {}
        self.errors: list[str] = []
        self.stderr: list[bytes] = []
        threading.Thread(target=self._read, daemon=True).start()
        threading.Thread(target=self._drain, daemon=True).start()

    def _drain(self) -> None:
        assert self.proc.stderr is not None
        for line in self.proc.stderr:
            if len(self.stderr) < 200:
                self.stderr.append(line)

    def _send(self, msg: dict) -> None:
        body = json.dumps(msg).encode()
        assert self.proc.stdin is not None
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.proc.stdin.flush()

    def _read(self) -> None:
        out = self.proc.stdout
        assert out is not None
        while True:
            length = None
            while True:
                line = out.readline()
                if not line:
                    return
                if line in (b"\r\n", b"\n"):
                    break
                if line.lower().startswith(b"content-length:"):
                    length = int(line.split(b":")[1])
            msg = json.loads(out.read(length or 0))
            self._dispatch(msg)

    def _dispatch(self, msg: dict) -> None:
        if "id" in msg and "method" in msg:  # a request from the server
            result: Any = [] if msg["method"] == "workspace/configuration" else None
            self._send({"jsonrpc": "2.0", "id": msg["id"], "result": result})
            return
        with self.lock:
            if "id" in msg:
                if "error" in msg:
                    err = msg["error"]
                    # Cancelled or superseded requests are normal under a storm.
                    # -32803: a preview over its time bound, an answer the render code gives.
                    if err.get("code") not in (-32800, -32801, -32803):
                        self.errors.append(json.dumps(err)[:300])
                self.results[msg["id"]] = msg.get("result")
            elif msg.get("method") == "textDocument/publishDiagnostics":
                self.diagnostics[msg["params"]["uri"]] = msg["params"]
            self.lock.notify_all()

    def request(self, method: str, params: dict) -> int:
        self.next_id += 1
        self._send({"jsonrpc": "2.0", "id": self.next_id, "method": method, "params": params})
        return self.next_id

    def wait(self, rid: int, timeout: float = 180) -> Any:
        end = time.monotonic() + timeout
        with self.lock:
            while rid not in self.results:
                left = end - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    raise TimeoutError(f"no answer to request {rid}")
                self.lock.wait(left)
            return self.results.pop(rid)

    def call(self, method: str, params: dict, timeout: float = 60) -> Any:
        return self.wait(self.request(method, params), timeout)

    def notify(self, method: str, params: dict) -> None:
        self._send({"jsonrpc": "2.0", "method": method, "params": params})

    def rss_mb(self) -> float:
        try:
            for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
        except OSError:
            pass
        return 0.0

    def close(self) -> None:
        try:
            self.call("shutdown", {}, timeout=20)
            self.notify("exit", {})
            self.proc.wait(timeout=20)
        except (TimeoutError, OSError, subprocess.TimeoutExpired):
            self.proc.kill()


def _pos(text: str, offset: int) -> dict:
    """LSP position (UTF-16) of a code-point offset in LF-only text."""
    line = text.count("\n", 0, offset)
    start = text.rfind("\n", 0, offset) + 1
    return {"line": line, "character": len(text[start:offset].encode("utf-16-le")) // 2}


def _clean(s: str) -> str:
    """Generated text for the document: LF endings (positions are counted on LF only), and
    lone surrogates as U+FFFD, as an editor's buffer holds them (the fuzz generator makes them
    for the parser; the final text must be a file mgfe-lint can read the same way)."""
    s = s.encode("utf-8", "surrogatepass").decode("utf-8", "replace")
    return s.replace("\r\n", "\n").replace("\r", "\n")


def storm(steps: int, minutes: float, seed: int, cwd: Path) -> dict:
    rng = random.Random(seed)
    path = cwd / "storm.mgf"
    uri = path.as_uri()
    text = _clean(scenes.scene(rng, size=400, nasty=0.25))
    path.write_text(text)
    base = len(text)
    c = Client(cwd)
    summary: dict[str, Any] = {"seed": seed}
    problems: list[str] = []
    try:
        init = c.call("initialize", {
            "processId": os.getpid(), "rootUri": cwd.as_uri(),
            "workspaceFolders": [{"uri": cwd.as_uri(), "name": "soak"}],
            "capabilities": {"textDocument": {"publishDiagnostics": {"versionSupport": True}}},
            "initializationOptions": {"diagnosticMode": "push"},
        }, timeout=120)  # fmt: skip
        caps = init["capabilities"]
        preview = "mgfe/preview" in str(caps.get("experimental", "")) or _has_preview(c)
        c.notify("initialized", {})
        version = 1
        c.notify("textDocument/didOpen", {"textDocument": {
            "uri": uri, "languageId": "mgf", "version": version, "text": text}})  # fmt: skip
        history: list[tuple[int, int, str]] = []  # (start, end of new text, old text) for undo
        counts: dict[str, int] = {}
        rss: list[float] = []
        pending: list[int] = []
        t0 = time.monotonic()
        deadline = t0 + minutes * 60 if minutes else None
        step = 0
        while (deadline is None and step < steps) or (deadline is not None and
                                                       time.monotonic() < deadline):  # fmt: skip
            step += 1
            op = rng.choices(["type", "delete", "word", "undo", "paste", "hover", "complete",
                              "format", "preview"],
                             [30, 15, 15, 12, 3, 10, 10, 3, 2 if preview else 0])[0]  # fmt: skip
            if op == "paste" and len(text) > 3 * base:
                op = "cut"  # the document stays near its size: growth then means a leak
            counts[op] = counts.get(op, 0) + 1
            n = len(text)
            if op in ("type", "delete", "word", "undo", "paste", "cut"):
                if op == "undo" and history:
                    start, end, new = history.pop()
                elif op == "type":
                    start = end = rng.randint(0, n)
                    new = _clean(
                        rng.choice(
                            [
                                "\n",
                                " ",
                                "v x =\n\tp 0 0 0\n",
                                "f a b c\n",
                                "xf -a 3 -t 1 0 0\n",
                                "xf\n",
                                "sph a ",
                                "0",
                                "# note\n",
                                "m",
                                "\\\n",
                                "{\n",
                                "}\n",
                                "é",
                            ]
                        )
                    )
                elif op == "delete":
                    start = rng.randint(0, n)
                    end = min(n, start + rng.randint(1, 80))
                    new = ""
                elif op == "cut":
                    start = rng.randint(0, n // 2)
                    end = start + n // 3
                    new = ""
                elif op == "word":
                    start = rng.randint(0, n)
                    end = min(n, start + rng.randint(0, 6))
                    new = rng.choice(["zz", "1e300", "-a", "a", "b", "=", "10", "cyl", "i"])
                else:
                    start = end = rng.randint(0, n)
                    new = _clean(scenes.scene(rng, size=rng.randint(100, 300), nasty=0.2))
                old = text[start:end]
                change = {"range": {"start": _pos(text, start), "end": _pos(text, end)},
                          "text": new}  # fmt: skip
                if op != "undo":
                    history.append((start, start + len(new), old))
                    del history[:-200]
                text = text[:start] + new + text[end:]
                version += 1
                c.notify("textDocument/didChange", {
                    "textDocument": {"uri": uri, "version": version},
                    "contentChanges": [change]})  # fmt: skip
            else:
                at = _pos(text, rng.randint(0, len(text)))
                doc = {"uri": uri}
                if op == "hover":
                    pending.append(
                        c.request("textDocument/hover", {"textDocument": doc, "position": at})
                    )
                elif op == "complete":
                    pending.append(
                        c.request("textDocument/completion", {"textDocument": doc, "position": at})
                    )
                elif op == "format":
                    pending.append(
                        c.request(
                            "textDocument/formatting",
                            {"textDocument": doc, "options": {"tabSize": 4, "insertSpaces": False}},
                        )
                    )
                else:
                    pending.append(
                        c.request("mgfe/preview", {"textDocument": doc, "width": 32, "height": 32})
                    )
            if len(pending) > 20:  # an editor waits for old answers eventually
                for rid in pending[:10]:
                    c.wait(rid)
                del pending[:10]
            if step % 100 == 0:
                rss.append(c.rss_mb())
            if c.proc.poll() is not None:
                problems.append(f"the server exited with {c.proc.returncode}")
                break
        for rid in pending:
            c.wait(rid)
        # Settle: the diagnostics of the last version, then the geometry pass's publish (none
        # when geometry finds nothing new): wait until they are mgfe-lint's, then a while more
        # in case a later publish changes them.
        path.write_text(text)
        lint = sorted(_lint_key(d) for d in _lint(path, cwd))
        got = _settle(c, uri, version, lint, problems)
        rss.append(c.rss_mb())
        server = sorted(_server_key(d) for d in (got or {}).get("diagnostics", []))
        if server != lint:
            only_s = [d for d in server if d not in lint][:5]
            only_l = [d for d in lint if d not in server][:5]
            problems.append(
                f"server and mgfe-lint differ: server only {only_s}, lint only {only_l}"
            )
        if len(lint) < 100:
            problems.append(f"only {len(lint)} findings: the storm needs a scene with hundreds")
        quarter = rss[len(rss) // 4] if rss else 0.0
        if rss and rss[-1] > 1.5 * quarter + 150:
            problems.append(f"memory grew from {quarter:.0f} MB to {rss[-1]:.0f} MB")
        # What the final text costs a server that only opened it: the storm may add what its
        # caches hold (parsed lines, previews' results), not what it failed to free.
        fresh = _fresh_rss(cwd, uri, text)
        if rss and rss[-1] > 1.5 * fresh + 100:
            problems.append(
                f"the storm's server holds {rss[-1]:.0f} MB; a new one opening the final text "
                f"{fresh:.0f} MB"
            )
        problems += [f"server error: {e}" for e in c.errors[:5]]
        summary.update({
            "steps": step, "seconds": round(time.monotonic() - t0, 1), "ops": counts,
            "final_findings": len(lint), "final_chars": len(text), "preview": preview,
            "rss_mb": {"first": round(rss[0], 1) if rss else None,
                       "quarter": round(quarter, 1), "max": round(max(rss, default=0), 1),
                       "last": round(rss[-1], 1) if rss else None, "fresh": round(fresh, 1)},
        })  # fmt: skip
    finally:
        c.close()
    summary["problems"] = problems
    return summary


#: Longer than the geometry delay plus a pass over the storm's scene: a publish that would
#: change the settled diagnostics comes within this.
QUIET_S = 1.5


def _settle(c: Client, uri: str, version: int, lint: list[tuple], problems: list[str]) -> Any:
    """The publish the final version settles on (None: none came)."""
    end = time.monotonic() + 120
    got = None
    while time.monotonic() < end:
        with c.lock:
            got = c.diagnostics.get(uri)
        if got is not None and got.get("version") == version:
            break
        time.sleep(0.1)
    else:
        problems.append("no diagnostics for the final version")
        return got
    end = time.monotonic() + 60  # the first pass over the scene imports the geometry package
    while time.monotonic() < end:
        server = sorted(_server_key(d) for d in got.get("diagnostics", []))
        if server == lint:
            break
        time.sleep(0.05)
        with c.lock:
            got = c.diagnostics.get(uri)
    time.sleep(QUIET_S)
    with c.lock:
        return c.diagnostics.get(uri)


def _fresh_rss(cwd: Path, uri: str, text: str) -> float:
    """Resident memory of a new server once it has published the diagnostics of `text`."""
    c = Client(cwd)
    try:
        c.call("initialize", {
            "processId": os.getpid(), "rootUri": cwd.as_uri(),
            "workspaceFolders": [{"uri": cwd.as_uri(), "name": "soak"}],
            "capabilities": {"textDocument": {"publishDiagnostics": {"versionSupport": True}}},
            "initializationOptions": {"diagnosticMode": "push"},
        }, timeout=120)  # fmt: skip
        c.notify("initialized", {})
        c.notify("textDocument/didOpen", {"textDocument": {
            "uri": uri, "languageId": "mgf", "version": 1, "text": text}})  # fmt: skip
        end = time.monotonic() + 120
        while time.monotonic() < end:
            with c.lock:
                if c.diagnostics.get(uri) is not None:
                    break
            time.sleep(0.05)
        return c.rss_mb()
    finally:
        c.close()


def _has_preview(c: Client) -> bool:
    try:
        import mgfe_lsp.server.preview  # noqa: F401

        return True
    except ImportError:
        return False


def _server_key(d: dict) -> tuple:
    s = d["range"]["start"]
    return (s["line"], s["character"], str(d.get("code")), d["message"])


def _lint_key(d: dict) -> tuple:
    return (d["line"] - 1, d["column"] - 1, d["code"], d["message"])


def _lint(path: Path, cwd: Path) -> list[dict]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("CI", None)
    p = subprocess.run(
        [sys.executable, "-m", "mgfe_lsp.lint.cli", "--no-cache", "--format", "json",
         "--exit-zero", path.name], cwd=cwd, env=env, capture_output=True, text=True,
        timeout=300,
    )  # fmt: skip
    return json.loads(p.stdout)["diagnostics"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--minutes", type=float, default=0.0, help="run for this long instead")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="mgfe-soak-") as tmp:
        root = Path(tmp)
        (root / ".git").mkdir()
        summary = storm(args.steps, args.minutes, args.seed, root)
    print(json.dumps(summary, indent=2))
    return 1 if summary["problems"] else 0


if __name__ == "__main__":
    sys.exit(main())
