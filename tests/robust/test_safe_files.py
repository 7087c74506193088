"""Safe file access: a scene cannot make mgfe read, quote or hang on anything outside its
workspace (the issue's D3 and D9), in every output format, with the CLI as a real process.

Every process runs under a timeout: a FIFO that blocked a read would fail the test, not hang it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from mgfe_lsp.semantics.checker import check_files, check_text
from mgfe_lsp.workspace import files
from mgfe_lsp.workspace.loader import Loader

REPO = Path(__file__).resolve().parents[2]
FORMATS = ["full", "concise", "github", "json", "sarif"]
SECRET = "s3cr3t-token-value-4711"
DEEP = "../" * 12
needs_posix = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs and /dev")


def lint(args: list[str], cwd: Path, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO), "MGFE_TEST_SECRET": SECRET}
    env.pop("CI", None)
    return subprocess.run(
        [sys.executable, "-m", "mgfe_lsp.lint.cli", "--no-cache", *args],
        capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout,
    )  # fmt: skip


@pytest.fixture
def ws(tmp_path: Path) -> Path:
    """A workspace (a VCS root) with a scene folder, and a secret file outside it."""
    root = tmp_path / "ws"
    (root / ".git").mkdir(parents=True)
    (root / "scenes").mkdir()
    (tmp_path / "outside.mgf").write_text(f"{SECRET} not a scene line\n")
    return root


def _codes(out: str) -> list[str]:
    return [d["code"] for d in json.loads(out)["diagnostics"]]


def _assert_no_leak(p: subprocess.CompletedProcess[str]) -> None:
    both = p.stdout + p.stderr
    assert SECRET not in both
    assert "root:x:0" not in both  # /etc/passwd's first line
    assert "Traceback" not in both


CASES = {
    "passwd": (f"i {DEEP}etc/passwd\n", "MG410"),
    "environ": (f"i {DEEP}proc/self/environ\n", "MG410"),
    "symlink-out": ("i leak.mgf\n", "MG410"),
    "dev-zero": (f"i {DEEP}dev/zero\n", "MG410"),
    "dev-urandom": (f"i {DEEP}dev/urandom\n", "MG410"),
    "ies-dev-zero": (f"ies {DEEP}dev/zero\n", "MG410"),
    "absolute": ("i /etc/passwd\n", "MG402"),
    "fifo": ("i pipe.mgf\n", "MG411"),
    "ies-fifo": ("ies pipe.ies\n", "MG411"),
    "grid-fifo": ("mpm fog =\n\tktgridfile pipe.grd\n", "MG411"),
}


def _prepare(ws: Path) -> dict[str, str]:
    """One scene file per case (all linted in one run); returns file name -> expected code."""
    scenes = ws / "scenes"
    (scenes / "leak.mgf").symlink_to(ws.parent / "outside.mgf")
    for name in ("pipe.mgf", "pipe.ies", "pipe.grd"):
        os.mkfifo(scenes / name)
    expected = {}
    for case, (text, code) in CASES.items():
        name = f"{case}.mgfe" if case == "grid-fifo" else f"{case}.mgf"
        (scenes / name).write_text(text)
        expected[name] = code
    return expected


@needs_posix
@pytest.mark.parametrize("fmt", FORMATS)
def test_refused_in_every_format(ws: Path, fmt: str) -> None:
    expected = _prepare(ws)
    p = lint(["--format", fmt, *sorted(expected)], ws / "scenes")
    assert p.returncode == 1, p.stderr  # findings, never a usage error (2) or a crash
    _assert_no_leak(p)
    if fmt == "json":
        got = {(d["file"], d["code"]) for d in json.loads(p.stdout)["diagnostics"]}
    elif fmt == "sarif":
        got = {
            (r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"], r["ruleId"])
            for r in json.loads(p.stdout)["runs"][0]["results"]
        }
    elif fmt == "github":
        got = {(name, code) for name, code in expected.items()
               if f"file={name},line=" in p.stdout and code in p.stdout}  # fmt: skip
    else:
        got = {(name, code) for name, code in expected.items() if f"{name}:1:" in p.stdout
               or f"{name}:2:" in p.stdout}  # fmt: skip
    for name, code in expected.items():
        assert any(f.endswith(name) and c == code for f, c in got), (name, code, p.stdout)
    if fmt == "json":  # one finding per case: nothing was parsed from a refused file
        found = [d for d in json.loads(p.stdout)["diagnostics"] if d["code"].startswith("MG4")]
        assert len(found) == len(expected), found


@needs_posix
def test_outside_allowed_still_refuses_devices(ws: Path) -> None:
    scenes = ws / "scenes"
    (scenes / "zero.mgf").symlink_to("/dev/zero")
    (scenes / "rand.ies").symlink_to("/dev/urandom")
    (scenes / "a.mgf").write_text(f"i zero.mgf\nies rand.ies\ni {DEEP}dev/zero\n")
    p = lint(["--allow-outside-workspace", "--format", "json", "a.mgf"], scenes)
    assert p.returncode == 1, p.stderr
    assert _codes(p.stdout) == ["MG411", "MG411", "MG411"]
    messages = [d["message"] for d in json.loads(p.stdout)["diagnostics"]]
    assert "character device" in messages[0]


def _outside_lamp(ws: Path) -> Path:
    (ws.parent / "lib").mkdir()
    (ws.parent / "lib" / "lamp.mgf").write_text("v a =\n\tp 0 0 0\n")
    scene = ws / "scenes" / "a.mgf"
    scene.write_text("i ../../lib/lamp.mgf\nv b =\n\tp 1 0 0\nv c =\n\tp 0 1 0\nf a b c\n")
    return scene


def test_outside_allowed_only_by_the_user(ws: Path) -> None:
    """The flag, the environment and a configuration the user names with `--config`."""
    scene = _outside_lamp(ws)
    refused = lint(["--format", "json", "a.mgf"], scene.parent)
    assert "MG410" in _codes(refused.stdout)
    allowed = lint(["--allow-outside-workspace", "--format", "json", "a.mgf"], scene.parent)
    assert allowed.returncode == 0 and _codes(allowed.stdout) == []
    env = {**os.environ, "PYTHONPATH": str(REPO), "MGFE_ALLOW_OUTSIDE_WORKSPACE": "1"}
    env.pop("CI", None)
    p = subprocess.run([sys.executable, "-m", "mgfe_lsp.lint.cli", "--no-cache", "--format",
                        "json", "a.mgf"], cwd=scene.parent, env=env, capture_output=True,
                       text=True, timeout=60)  # fmt: skip
    assert p.returncode == 0 and _codes(p.stdout) == [], p.stderr
    user = ws.parent / "user.toml"  # the user's own file, outside the scanned tree
    user.write_text("allow-outside-workspace = true\n")
    mine = lint(["--config", str(user), "--format", "json", "a.mgf"], scene.parent)
    assert _codes(mine.stdout) == [] and "warning" not in mine.stderr


@pytest.mark.parametrize(
    "config, key",
    [("allow-outside-workspace = true\n", "allow-outside-workspace"),
     ('workspace-root = ".."\n', "workspace-root"),
     ('workspace-root = "/"\n', "workspace-root")],
)  # fmt: skip
def test_project_config_cannot_open_its_own_workspace(ws: Path, config: str, key: str) -> None:
    """The scanned tree's own mgfe.toml is as untrusted as its scenes: it may not lift the
    protection for them, and says so."""
    scene = _outside_lamp(ws)
    (ws / "mgfe.toml").write_text(config)
    for fmt in ("json", "github"):
        p = lint(["--format", fmt, "a.mgf"], scene.parent)
        assert p.returncode == 1, p.stderr
        assert "MG410" in p.stdout
        (warning,) = [ln for ln in p.stderr.splitlines() if "warning" in ln]
        assert f"mgfe.toml: `{key}`" in warning and "is ignored" in warning
        assert "--allow-outside-workspace" in warning
    shown = json.loads(lint(["--show-settings", "a.mgf"], scene.parent).stdout)
    assert shown["allow-outside-workspace"] is False


def test_project_config_may_narrow_the_root(ws: Path) -> None:
    (ws / "scenes" / "lamp.mgf").write_text("v a =\n\tp 0 0 0\n")
    (ws / "lib.mgf").write_text("v a =\n\tp 0 0 0\n")
    (ws / "mgfe.toml").write_text('workspace-root = "scenes"\n')
    scene = ws / "scenes" / "a.mgf"
    scene.write_text("i lamp.mgf\ni ../lib.mgf\n")
    p = lint(["--format", "json", "a.mgf"], scene.parent)
    assert _codes(p.stdout) == ["MG410"] and "warning" not in p.stderr


@needs_posix
def test_fifo_and_device_named_or_walked_do_not_hang(ws: Path) -> None:
    scenes = ws / "scenes"
    os.mkfifo(scenes / "pipe.mgf")
    (scenes / "zero.mgf").symlink_to("/dev/zero")
    (scenes / "ok.mgf").write_text("# empty\n")
    walked = lint(["--format", "json", "."], scenes)
    assert walked.returncode == 0, walked.stderr
    assert "skipped" in walked.stderr and "pipe.mgf" in walked.stderr
    named = lint(["--format", "json", "pipe.mgf", "ok.mgf"], scenes)
    assert named.returncode == 1 and _codes(named.stdout) == ["MG411"]


@needs_posix
def test_components_scan_does_not_follow_refused_includes(ws: Path) -> None:
    """With several inputs the runner scans includes to group them: it must not open them."""
    scenes = ws / "scenes"
    os.mkfifo(scenes / "pipe.mgf")
    (scenes / "a.mgf").write_text(f"i pipe.mgf\ni {DEEP}dev/zero\n")
    (scenes / "b.mgf").write_text("i a.mgf\n")
    p = lint(["--format", "json", "--jobs", "2", "a.mgf", "b.mgf"], scenes)
    assert sorted(_codes(p.stdout)) == ["MG410", "MG411"], p.stderr


def test_cache_keeps_refusals_without_reading(ws: Path, tmp_path: Path) -> None:
    scene = ws / "scenes" / "a.mgf"
    (ws / "scenes" / "leak.mgf").symlink_to(ws.parent / "outside.mgf")
    scene.write_text("i leak.mgf\n")
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("CI", None)
    args = [sys.executable, "-m", "mgfe_lsp.lint.cli", "--format", "json",
            "--cache-dir", str(tmp_path / "cache"), "a.mgf"]  # fmt: skip
    runs = [subprocess.run(args, capture_output=True, text=True, cwd=scene.parent, env=env,
                           timeout=60) for _ in range(2)]  # fmt: skip
    assert [_codes(r.stdout) for r in runs] == [["MG410"], ["MG410"]]
    cache_text = "".join(p.read_text() for p in (tmp_path / "cache").rglob("*.json"))
    assert SECRET not in cache_text
    # Pointing the link inside the workspace is seen: the cached refusal is not reused.
    (ws / "scenes" / "leak.mgf").unlink()
    (ws / "scenes" / "inner.mgf").write_text("# fine\n")
    (ws / "scenes" / "leak.mgf").symlink_to("inner.mgf")
    again = subprocess.run(args, capture_output=True, text=True, cwd=scene.parent, env=env,
                           timeout=60)  # fmt: skip
    assert _codes(again.stdout) == []


def test_file_too_large_is_refused_before_reading(ws: Path) -> None:
    big = ws / "scenes" / "big.mgf"
    with open(big, "wb") as f:  # sparse: no disk space, but stat says 65 MiB
        f.truncate(files.MAX_FILE_BYTES + 1)
    (ws / "scenes" / "a.mgf").write_text("i big.mgf\n")
    p = lint(["--format", "json", "a.mgf"], ws / "scenes")
    assert _codes(p.stdout) == ["MG412"], p.stderr
    assert "larger than" in json.loads(p.stdout)["diagnostics"][0]["message"]


# ------------------------------------------------------------------ the module itself


def test_find_root(tmp_path: Path) -> None:
    deep = tmp_path / "a" / "b" / "c"
    deep.mkdir(parents=True)
    scene = deep / "s.mgf"
    scene.write_text("")
    assert files.find_root(str(scene)) == deep.as_posix()  # no marker: the file's folder
    (tmp_path / "a" / ".hg").mkdir()
    assert files.find_root(str(scene)) == (tmp_path / "a").as_posix()
    (tmp_path / "a" / "b" / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    assert files.find_root(str(scene)) == (tmp_path / "a").as_posix()  # no [tool.mgfe]
    (tmp_path / "a" / "b" / "pyproject.toml").write_text("[tool.mgfe]\nselect = ['ALL']\n")
    assert files.find_root(str(scene)) == (tmp_path / "a" / "b").as_posix()
    (deep / "mgfe.toml").write_text("")
    assert files.find_root(str(scene)) == deep.as_posix()
    assert files.find_root(str(scene), configured=str(tmp_path)) == tmp_path.as_posix()


def test_read_bytes_caps_and_refuses(tmp_path: Path) -> None:
    p = tmp_path / "f.mgf"
    p.write_bytes(b"x" * 100)
    assert files.read_bytes(str(p)) == b"x" * 100
    capped = files.read_bytes(str(p), max_bytes=99)
    assert isinstance(capped, files.Refusal) and capped.kind == files.TOO_LARGE
    assert files.read_bytes(str(p), max_bytes=10, truncate=True) == b"x" * 10
    d = files.read_bytes(str(tmp_path))
    assert isinstance(d, files.Refusal) and d.kind == files.DIRECTORY
    m = files.read_bytes(str(tmp_path / "nope"))
    assert isinstance(m, files.Refusal) and m.kind == files.MISSING
    out = files.read_bytes(str(p), files.Scope(str(tmp_path / "sub")))
    assert isinstance(out, files.Refusal) and out.kind == files.OUTSIDE
    assert files.read_bytes(str(p), files.Scope(str(tmp_path))) == b"x" * 100


@needs_posix
def test_proc_file_reported_size_zero_is_still_capped() -> None:
    # /proc files report size 0 to stat: the cap must hold on what is actually read.
    data = files.read_bytes("/proc/self/status", max_bytes=8)
    assert isinstance(data, files.Refusal) and data.kind == files.TOO_LARGE


@needs_posix
def test_fifo_read_returns_at_once(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    result: list[object] = []
    t = threading.Thread(target=lambda: result.append(files.read_bytes(str(fifo))), daemon=True)
    t.start()
    t.join(10)
    assert not t.is_alive(), "reading a FIFO blocked"
    assert isinstance(result[0], files.Refusal) and result[0].kind == files.SPECIAL
    assert files.read_head(str(fifo)) is None


def test_api_check_text_refuses_outside(ws: Path) -> None:
    (ws / "scenes" / "leak.mgf").symlink_to(ws.parent / "outside.mgf")
    res = check_text("i leak.mgf\n", str(ws / "scenes" / "a.mgf"))
    assert [d.code for d in res.diagnostics] == ["MG410"]
    assert all(SECRET not in d.message for d in res.diagnostics)
    assert len(res.parses) == 1  # the refused file was never parsed


def test_scope_from_loader_settings(ws: Path) -> None:
    (ws.parent / "lib.mgf").write_text("v a =\n\tp 0 0 0\n")
    scene = ws / "scenes" / "a.mgf"
    scene.write_text("i ../../lib.mgf\n")
    loader = Loader(scope_for=files.Scopes(allow_outside=True))
    res = check_files([scene], loader=loader)
    assert [d.code for d in res.diagnostics] == []
    assert len(res.parses) == 2


def test_configuration_is_read_with_a_cap(ws: Path) -> None:
    """The scanned tree's mgfe.toml is read like any file it holds: capped before reading."""
    (ws / "scenes" / "a.mgf").write_text("v a =\n\tp 0 0 0\n")
    with open(ws / "mgfe.toml", "w") as f:
        f.write("# padding\n" * 200_000)  # 2 MB of comments
    p = lint(["a.mgf"], ws / "scenes")
    assert p.returncode == 2  # a configuration it cannot use: exit 2, before any work
    assert "mgfe.toml: cannot read the configuration: larger than 1,048,576 bytes" in p.stderr
