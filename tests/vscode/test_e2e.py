"""End to end in real VS Code: the built .vsix in code-server, driven in headless Chromium.

One code-server session per scenario (`features`, `disabled`, `setup`); each test asserts on
what the browser saw or on the files VS Code saved. Screenshots stay in
vscode-extension/e2e-artifacts/<scenario>/.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from mgfe_lsp.fmt import FormatOptions, format_text

sys.path.insert(0, str(Path(__file__).parent))
import harness  # noqa: E402

missing = harness.missing_tools()
if missing and not harness.REQUIRED:
    pytest.skip(f"needs {', '.join(missing)} for VS Code end to end", allow_module_level=True)


FORMAT_INDENT = 3


def server_has(method: str) -> bool:
    from mgfe_lsp.server.app import server

    return method in server.protocol.fm.features


@pytest.fixture(scope="session")
def vscode_build() -> tuple[Path, Path]:
    return harness.install_code_server(), harness.build_vsix()


@pytest.fixture(scope="module")
def features(vscode_build, tmp_path_factory) -> harness.Run:
    # A formatter option from the editor's settings: format on save must follow it.
    settings = {"mgfe.interpreter": [sys.executable], "mgfe.format.indent": FORMAT_INDENT}
    # Steps whose server feature has not landed yet are skipped (their tests say so).
    skip = tuple(
        step for step, method in (("rename", "textDocument/rename"), ("preview", "mgfe/preview"))
        if not server_has(method)
    )  # fmt: skip
    return harness.run_scenario(
        *vscode_build, "features", settings, tmp_path_factory.mktemp("f"), skip=skip
    )


def test_diagnostics_squiggles_and_problems_panel(features: harness.Run) -> None:
    step = features.step("diagnostics")
    assert step["ok"], step
    assert step["squiggles"] >= 1
    rows = " | ".join(step["problems"])
    assert "MG201" in rows and "undefined vertex" in rows, rows
    assert "zz" in rows


def test_hover_shows_entity_documentation(features: harness.Run) -> None:
    step = features.step("hover")
    assert step["ok"], step
    assert "sph" in step["text"] and "Sphere" in step["text"], step["text"]


def test_completion_lists_names_in_scope(features: harness.Run) -> None:
    step = features.step("completion")
    assert step["ok"], step
    assert {"a", "b", "c"} <= set(step["labels"]), step["labels"]


def test_definition_across_include(features: harness.Run) -> None:
    step = features.step("definition")
    assert step["ok"], step
    assert "materials.mgf" in step["tab"]
    # (the workspace copy is renamed by a later step: read the corpus original)
    library = (harness.CORPUS / "valid" / "lib" / "materials.mgf").read_text().splitlines()
    line = next(i for i, t in enumerate(library, 1) if t.startswith("m white ="))
    assert step["cursor"].startswith(f"Ln {line},"), step["cursor"]


def test_rename_across_include(features: harness.Run) -> None:
    if not server_has("textDocument/rename"):
        pytest.skip("the server has no rename yet")
    step = features.step("rename")
    assert step["ok"], step
    cornell = (features.workspace / "cornell.mgf").read_text()
    library = (features.workspace / "lib" / "materials.mgf").read_text()
    assert "m chalkwhite =" in library and "m white =" not in library
    assert "m chalkwhite" in cornell and "m white\n" not in cornell


def test_format_on_save_changes_the_document(features: harness.Run) -> None:
    step = features.step("formatOnSave")
    assert step["ok"], step
    saved = (features.workspace / "unformatted.mgf").read_text()
    typed = harness.unformatted() + "# edited in VS Code"
    assert saved != typed
    assert saved == format_text(typed, FormatOptions(indent=FORMAT_INDENT), path="unformatted.mgf")
    assert saved != format_text(typed, path="unformatted.mgf")  # the setting took effect


def test_preview_shows_a_non_blank_image(features: harness.Run) -> None:
    if not server_has("mgfe/preview"):
        pytest.skip("the server has no mgfe/preview yet")
    step = features.step("preview")
    assert step["ok"], step
    from PIL import Image

    with Image.open(features.outdir / "preview-image.png") as im:
        rgb = im.convert("RGB")
        assert rgb.size == tuple(step["size"])
        colours = rgb.getcolors(maxcolors=1 << 20) or []
    assert len(colours) > 8, "the preview is blank"
    background = max(n for n, _ in colours)
    # car.mgfe's chase camera sees the car small: a few hundred pixels of it, shaded.
    assert rgb.size[0] * rgb.size[1] - background > 200, "the preview is (almost) one colour"
    assert step["timeShown"], "car.mgfe is animated: the time slider must show"
    # Two cameras: the picker offers both, and the other one renders another image.
    assert step["cameras"] == ["chase", "top"] and step["chosen"] == "top"
    first = (features.outdir / "preview-image.png").read_bytes()
    assert (features.outdir / "preview-camera2.png").read_bytes() != first


def test_negative_control_server_disabled(vscode_build, tmp_path_factory) -> None:
    """The same diagnostics step with the server disabled must fail: the assertion is real."""
    settings = {"mgfe.interpreter": [sys.executable], "mgfe.server.enable": False}
    run = harness.run_scenario(
        *vscode_build, "disabled", settings, tmp_path_factory.mktemp("d"), timeout_ms=12000
    )
    step = run.step("diagnostics")
    assert not step["ok"], "diagnostics appeared with the server disabled"
    assert "squiggly-error" in step["error"] or "MG201" in step["error"], step


def test_new_user_one_click_private_environment(vscode_build, tmp_path_factory) -> None:
    """No interpreter configured, no Python extension, mgfe not importable: the extension offers
    the set-up; one click creates a venv in its storage from the bundled wheel (pip installs the
    dependencies from the package index), and diagnostics follow."""
    tmp = tmp_path_factory.mktemp("s")
    run = harness.run_scenario(
        *vscode_build, "setup", {}, tmp, timeout_ms=60000, checkout_on_path=False
    )
    step = run.step("setup")
    assert step["ok"], step
    venvs = list((tmp / "data" / "User" / "globalStorage").glob("*/venv/bin/python"))
    assert len(venvs) == 1, venvs
    p = subprocess.run(
        [str(venvs[0]), "-c", "import mgfe_lsp, sys; print(mgfe_lsp.__file__)"],
        capture_output=True, text=True, check=True, env={"PATH": os.environ["PATH"]}, cwd=tmp,
    )  # fmt: skip
    assert "site-packages" in p.stdout and str(harness.ROOT) not in p.stdout, p.stdout
    # The time from the click to the first squiggle is recorded in the artefacts'
    # result.json (secondsToDiagnostics), not asserted: it depends on the package index.
