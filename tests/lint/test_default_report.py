"""The default terminal report: errors and warnings shown, the rest counted; repeats capped;
scene text escaped; no scene file is an error; upper-case names collected; a closed pipe."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import pytest
from lintkit import CORPUS, REPO, TRIANGLE

#: `cone` with equal radii is a hint ("use `cyl`"), `f a b zz` an error.
HINT_ONLY = TRIANGLE + "cone a 1 b 1\n"
ERROR_AND_HINT = HINT_ONLY + "f a b zz\n"


def test_hints_are_counted_not_shown(tree, lint):
    root = tree({"s.mgf": ERROR_AND_HINT})
    r = lint("s.mgf", cwd=root)
    assert r.code == 1
    assert "MG201" in r.out and "hint:" not in r.out
    last = r.out.rstrip().splitlines()[-1]
    assert last.startswith("Found 1 problem (1 error) in 1 file")
    assert "1 hint not shown (--show-severity hint shows them)" in last
    shown = lint("--show-severity", "hint", "s.mgf", cwd=root)
    assert "hint:" in shown.out and "not shown" not in shown.out


def test_only_hidden_findings_say_so(tree, lint):
    r = lint("s.mgf", cwd=tree({"s.mgf": HINT_ONLY}))
    assert r.code == 0
    assert r.out.strip() == (
        "No errors or warnings (1 file); 1 hint not shown (--show-severity hint shows them)."
    )


def test_show_severity_from_the_configuration(tree, lint):
    root = tree({"mgfe.toml": 'show-severity = "hint"\n', "s.mgf": HINT_ONLY})
    assert "hint:" in lint("s.mgf", cwd=root).out
    bad = tree({"mgfe.toml": 'show-severity = "loud"\n'})
    assert lint("s.mgf", cwd=bad).code == 2


@pytest.mark.parametrize("fmt", ["json", "sarif"])
def test_machine_formats_keep_everything(tree, lint, fmt):
    root = tree({"s.mgf": ERROR_AND_HINT})
    out = lint("--format", fmt, "s.mgf", cwd=root).json()
    if fmt == "json":
        assert sorted(d["severity"] for d in out["diagnostics"]) == ["error", "hint"]
    else:
        assert sorted(x["level"] for x in out["runs"][0]["results"]) == ["error", "note"]


def test_repeats_are_capped_in_the_terminal_only(tree, lint):
    scene = TRIANGLE + "".join(f"f a b u{i}\n" for i in range(25))
    root = tree({"s.mgf": scene})
    r = lint("--format", "concise", "s.mgf", cwd=root)
    lines = r.out.splitlines()
    assert sum(": MG201 " in ln for ln in lines) == 10
    assert "s.mgf: 15 more MG201 (undefined-vertex) in this file not shown" in r.out
    assert "Found 25 problems (25 errors)" in lines[-1]
    assert len(lint("--format", "json", "s.mgf", cwd=root).json()["diagnostics"]) == 25
    everything = lint("--format", "concise", "--max-per-rule", "0", "s.mgf", cwd=root)
    assert sum(": MG201 " in ln for ln in everything.out.splitlines()) == 25


def test_corpus_reports_show_no_info_or_hint(lint):
    for folder in ("valid", "invalid", "real"):
        r = lint("--isolated", "--exit-zero", f"corpus/{folder}", cwd=REPO)
        assert " info: " not in r.out and " hint: " not in r.out, folder
    assert (CORPUS / "real").is_dir()


CONTROL = TRIANGLE.encode() + b"f a \x1b]0;pwned\x07 \x1b[2J c\xff\xfe\n"


@pytest.mark.parametrize("fmt", ["full", "concise", "github", "json", "sarif"])
def test_scene_text_is_escaped(tree, lint, fmt):
    root = tree({"s.mgf": CONTROL})
    r = lint("--format", fmt, "s.mgf", cwd=root)
    assert r.code == 1
    assert "\x1b" not in r.out and "\x07" not in r.out
    assert not any(0xD800 <= ord(c) <= 0xDFFF for c in r.out)  # encodes as UTF-8
    r.out.encode("utf-8")
    if fmt in ("full", "concise", "github"):
        assert "\\x1b]0;pwned\\x07" in r.out
    if fmt == "full":
        frame = [ln for ln in r.out.splitlines() if ln.startswith("8 |")][0]
        assert frame == "8 | f a \\x1b]0;pwned\\x07 \\x1b[2J c\\xff\\xfe"
    if fmt in ("json", "sarif"):
        json.loads(r.out)


def test_caret_under_an_escaped_word(tree, lint):
    root = tree({"s.mgf": TRIANGLE.encode() + b"f a \x1bx c\n"})
    lines = lint("s.mgf", cwd=root).out.splitlines()
    frame = lines.index("8 | f a \\x1bx c")
    assert lines[frame + 1] == "  |     " + "^" * len("\\x1bx")


def test_binary_file_is_reported_as_binary(tree, lint):
    root = tree({"pic.mgf": bytes(range(256)) * 16, "ok.mgf": TRIANGLE})
    r = lint(".", cwd=root)
    assert "skipped pic.mgf: binary file, not a scene" in r.err
    assert "\x00" not in r.out + r.err and r.code == 0
    # Named on its own it is an input file: a finding (exit 1), never a usage error (2), and
    # its bytes are not quoted.
    alone = lint("pic.mgf", cwd=root)
    assert alone.code == 1, alone.err
    assert "pic.mgf:1:1: MG411 error: cannot read the file: a binary file" in alone.out
    assert "\\x" not in alone.out and "\x00" not in alone.out + alone.err


def test_nul_in_a_scene_is_still_a_scene(lint):
    r = lint("--isolated", "corpus/invalid/nul_byte.mgf", cwd=REPO)
    assert r.code == 1 and "binary" not in r.err
    assert "\\x00" in r.out and "\x00" not in r.out


def test_named_path_without_scenes_is_an_error(tree, lint):
    root = tree({"empty/notes.txt": "x", "full/a.mgf": TRIANGLE})
    r = lint("empty", "full", cwd=root)
    assert r.code == 2
    assert "empty: no scene file (*.mgf, *.mgfe) found" in r.err
    assert "All checks passed" not in r.out
    assert lint("full", cwd=root).code == 0


def test_upper_case_suffixes_are_collected(tree, lint):
    root = tree({"OLD/SCENE.MGF": TRIANGLE + "f a b zz\n", "OLD/CAR.MGFE": "o car\no\n"})
    r = lint("--format", "json", ".", cwd=root)
    assert r.json()["summary"]["files"] == 2
    assert {d["file"] for d in r.json()["diagnostics"]} == {"OLD/SCENE.MGF"}


def test_closed_pipe_ends_quietly(tree):
    scene = TRIANGLE + "".join(f"f a b u{i}\n" for i in range(3000))
    root = tree({"s.mgf": scene})
    read, write = os.pipe()
    os.close(read)  # the reader went away (`mgfe-lint | head` once head has its lines)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    p = subprocess.run(
        [sys.executable, "-m", "mgfe_lsp.lint.cli", "--no-cache", "--max-per-rule", "0", "s.mgf"],
        stdout=write, stderr=subprocess.PIPE, cwd=root, env=env, timeout=120,
    )  # fmt: skip
    os.close(write)
    assert p.returncode == 141
    assert p.stderr == b""


def test_readme_example_output_is_current(lint):
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    block = re.search(r"```console\n(.*?)```", readme, re.S).group(1)
    command, _, rest = block.partition("\n")
    assert command == "$ mgfe-lint corpus/invalid/undefined_vertex.mgf"
    shown = rest.split("\n$ ", 1)[0]
    r = lint(*command.split()[2:], cwd=REPO)
    assert r.out == shown + "\n"


def test_strict_reading_from_the_configuration(tree, lint):
    scene = TRIANGLE + "F a b c\n"  # an unknown entity: a warning by default (mgflib skips it)
    root = tree({"s.mgf": scene})
    assert lint("s.mgf", cwd=root).code == 0
    assert lint("--fail-on", "warning", "s.mgf", cwd=root).code == 1
    strict = tree({"strict/mgfe.toml": '[severity]\nMG101 = "error"\n', "strict/s.mgf": scene})
    r = lint("s.mgf", cwd=strict / "strict")
    assert (
        r.code == 1
        and "MG101 error: unknown entity `F`; keywords are case-sensitive: did you mean `f`?"
        in r.out
    )


def test_printable_escapes_exactly_the_unsafe_code_points():
    from mgfe_lsp.util import _UNSAFE, printable

    for c in [*_UNSAFE, 0x09, 0x20, 0x7E, 0xA0, 0xE9, 0x2027, 0x202F, 0x2065, 0x206A, 0x1F600]:
        s = f"a{chr(c)}b"
        assert (printable(s) == s) == (c not in _UNSAFE), hex(c)
    assert printable("caf\udcff \x1b[2J \u202e") == "caf\\xff \\x1b[2J \\u202e"
