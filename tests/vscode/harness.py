"""Build the VS Code extension, install code-server, and run a scenario in real VS Code.

code-server is VS Code served to a browser; headless Chromium (Debian's, never a downloaded
one) driven by playwright-core plays the user. The installs are cached in `MGFE_VSCODE_CACHE`
(default `~/.cache/mgfe-vscode`), so a second run skips them.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXT = ROOT / "vscode-extension"
CORPUS = ROOT / "corpus"
ARTIFACTS = EXT / "e2e-artifacts"
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
CACHE = Path(os.environ.get("MGFE_VSCODE_CACHE", Path.home() / ".cache" / "mgfe-vscode"))
#: CI sets this: a missing tool is then a failure, not a skip.
REQUIRED = os.environ.get("MGFE_REQUIRE_E2E") == "1"


def missing_tools() -> list[str]:
    tools = [t for t in ("node", "npm", "rg") if shutil.which(t) is None]
    if not Path(CHROMIUM).exists():
        tools.append(CHROMIUM)
    return tools


def _run(argv: list[str], cwd: Path, timeout: float, env: dict[str, str] | None = None) -> str:
    p = subprocess.run(
        argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    if p.returncode != 0:
        tail = f"{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
        raise RuntimeError(f"{' '.join(argv)} failed ({p.returncode}):\n{tail}")
    return p.stdout


def npm_env() -> dict[str, str]:
    return {**os.environ, "npm_config_cache": str(CACHE / "npm"), "npm_config_fund": "false",
            "npm_config_audit": "false", "npm_config_update_notifier": "false"}  # fmt: skip


def install_node_modules() -> None:
    """`npm ci` once per package-lock.json (the stamp records which one)."""
    lock = (EXT / "package-lock.json").read_bytes()
    stamp = EXT / "node_modules" / ".mgfe-lock-hash"
    digest = hashlib.sha256(lock).hexdigest()
    if stamp.is_file() and stamp.read_text() == digest:
        return
    _run(["npm", "ci", "--prefer-offline", "--loglevel=error"], EXT, 600, npm_env())
    stamp.write_text(digest)


def build_vsix() -> Path:
    """The documented build: compile, bundle this checkout's wheel, `vsce package`."""
    install_node_modules()
    _run(["npm", "run", "package"], EXT, 600, {**npm_env(), "PYTHON": sys.executable})
    vsix = EXT / "mgfe.vsix"
    assert vsix.is_file()
    return vsix


def install_code_server() -> Path:
    out = _run(["bash", str(EXT / "scripts" / "install-code-server.sh"), str(CACHE)], ROOT, 900)
    return Path(out.strip().splitlines()[-1])


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


USER_SETTINGS = {
    "workbench.startupEditor": "none",
    "security.workspace.trust.enabled": False,
    "telemetry.telemetryLevel": "off",
    "update.mode": "none",
    "extensions.autoCheckUpdates": False,
    "extensions.autoUpdate": False,
    "extensions.ignoreRecommendations": True,
    "git.enabled": False,
    "workbench.tips.enabled": False,
    "editor.hover.delay": 100,
    "chat.commandCenter.enabled": False,
}


def make_workspace(dest: Path, settings: dict[str, object]) -> Path:
    """Corpus scenes: a broken one, one with includes, an animated one with a camera."""
    ws = dest / "ws"
    valid = CORPUS / "valid"
    for rel in ("cornell.mgf", "lib/materials.mgf", "sub/lamp.mgf", "car.mgfe", "jaguar.mgfe"):
        (ws / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(valid / rel, ws / rel)
    broken = (CORPUS / "invalid" / "undefined_vertex.mgf").read_text()
    (ws / "undefined_vertex.mgf").write_text(broken)
    # The same scene, cut before the face: completing after `f a b ` offers the vertices.
    (ws / "completion.mgf").write_text(broken.replace("f a b zz\n", "f a b "))
    (ws / "unformatted.mgf").write_text(unformatted())
    # A second camera, so the preview offers a camera picker.
    with (ws / "car.mgfe").open("a") as f:
        f.write("\n# a second camera, looking down on the road\n" + SECOND_CAMERA)
    (ws / ".vscode").mkdir()
    (ws / ".vscode" / "settings.json").write_text(json.dumps(settings, indent=2))
    return ws


SECOND_CAMERA = "cam top =\neye 20 -40 160\ncenter 20 -40 0\nup 0 1 0\nview 60 60\n"


def unformatted() -> str:
    """corpus/valid/transforms.mgf with its indentation and spacing spoiled."""
    text = (CORPUS / "valid" / "transforms.mgf").read_text()
    return text.replace("\t", "     ").replace(" 0 0", "   0  0")


@dataclass
class Run:
    result: dict
    outdir: Path
    workspace: Path
    code_server_log: str

    def step(self, name: str) -> dict:
        return self.result["steps"].get(name, {"ok": False, "error": "step did not run"})


def run_scenario(
    code_server: Path, vsix: Path, scenario: str, settings: dict[str, object], tmp: Path,
    timeout_ms: int = 30000, skip: tuple[str, ...] = (), checkout_on_path: bool = True,
) -> Run:  # fmt: skip
    outdir = ARTIFACTS / scenario
    shutil.rmtree(outdir, ignore_errors=True)
    outdir.mkdir(parents=True)
    ws = make_workspace(tmp, settings)
    home = tmp / "home"
    data, exts = tmp / "data", tmp / "extensions"
    (data / "User").mkdir(parents=True)
    (data / "User" / "settings.json").write_text(json.dumps(USER_SETTINGS))
    (tmp / "tmp").mkdir()
    env = {
        **os.environ,
        "HOME": str(home),
        "XDG_CONFIG_HOME": str(home / ".config"),
        "XDG_DATA_HOME": str(home / ".local" / "share"),
        "XDG_CACHE_HOME": str(home / ".cache"),
        "TMPDIR": str(tmp / "tmp"),
        "PIP_DISABLE_PIP_VERSION_CHECK": "1",
        # The private environment's pip downloads the dependencies once per machine.
        "PIP_CACHE_DIR": str(CACHE / "pip"),
    }
    env.pop("PYTHONPATH", None)
    if checkout_on_path:  # the server the extension starts imports this checkout's mgfe_lsp
        env["PYTHONPATH"] = str(ROOT)
    base = [str(code_server), "--user-data-dir", str(data), "--extensions-dir", str(exts)]
    _run([*base, "--install-extension", str(vsix)], tmp, 120, env)
    port = free_port()
    log_path = outdir / "code-server.log"
    with log_path.open("w") as log:
        cs = subprocess.Popen(
            [*base, "--bind-addr", f"127.0.0.1:{port}", "--auth", "none", "--disable-telemetry",
             "--disable-update-check", "--disable-workspace-trust",
             "--disable-getting-started-override", str(ws)],
            env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=2).read()
                break
            except OSError:
                if time.monotonic() > deadline or cs.poll() is not None:
                    tail = log_path.read_text()[-3000:]
                    raise RuntimeError(f"code-server did not start:\n{tail}") from None
                time.sleep(0.3)
        url = f"http://127.0.0.1:{port}/?folder={ws}"
        drive = EXT / "test" / "e2e" / "drive.js"
        p = subprocess.run(
            ["node", str(drive), url, str(outdir), scenario],
            cwd=EXT, capture_output=True, text=True, timeout=900, check=False,
            env={**os.environ, "E2E_TIMEOUT_MS": str(timeout_ms), "CHROMIUM": CHROMIUM,
                 "E2E_SKIP": ",".join(skip)},
        )  # fmt: skip
        (outdir / "drive.log").write_text(p.stderr + p.stdout)
        result_file = outdir / "result.json"
        if not result_file.is_file():
            raise RuntimeError(f"the browser script wrote no result:\n{p.stderr[-3000:]}")
        result = json.loads(result_file.read_text())
    finally:
        os.killpg(cs.pid, signal.SIGTERM)  # the launcher, extension host and our server
        try:
            cs.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(cs.pid, signal.SIGKILL)
    return Run(result, outdir, ws, log_path.read_text(errors="replace"))
