"""Every case of mgflib's verdict table, through our checker.

A case mgflib rejects must get an error on the case's own lines (the preamble defines vertices
only); a case it accepts must get none, except where a spec rule says otherwise (documented
below, case by case). mgflib's known defects are listed too.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from oracle import verdict_cases

from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.semantics.checker import check_files

CASES = verdict_cases()

#: Accepted by mgflib, an error for us: case -> (our code, the spec rule).
SPEC_ERRORS = {
    "xf -a 0 -t 1 0 0\\nxf": ("MG302", "`-a N` needs a positive integer"),
    "xf -a -3 -t 1 0 0\\nxf": ("MG302", "`-a N` needs a positive integer"),
    "xf -a x -t 1 0 0\\nxf": ("MG105", "`-a` takes an integer count"),
    "xf -a 2.5 -t 1 0 0\\nxf": ("MG105", "`-a` takes an integer count"),
    "v q = q": ("MG208", "self-template of an undefined name (LBNL rejects it)"),
    "m foo =\\nrd .6\\nrs .6 0\\nf a b c": ("MG311", "rd + rs = 1.2 > 1 (mgf2rad rejects)"),
    "m foo =\\nrd .3\\ntd .3\\nrs .3 0\\nts .3 0\\nf a b c": ("MG311", "sum 1.2 > 1"),
}
#: Rejected by mgflib only through one of its bugs: case -> the warning we give instead.
MGFLIB_DEFECTS = {
    "cspec 550 560 1 0": "MG314",
}
#: mgflib crashes; we give a clear error: case -> our code.
CRASHES = {"xf -a\\nxf": "MG104"}


def _preamble_lines(text: str, case: str) -> int:
    body = case.replace("\\n", "\n").replace("\\t", "\t")
    return text[: len(text) - len(body) - 1].count("\n")


@pytest.mark.parametrize(("case", "code", "text"), CASES, ids=[c[0] for c in CASES])
def test_verdict_case(case: str, code: str, text: str, tmp_path: Path) -> None:
    path = tmp_path / "case.mgf"
    path.write_text(text)
    result = check_files([path])
    parse = result.parses[next(iter(result.parses))]
    first_case_line = _preamble_lines(text, case)
    on_case = [d for d in result.diagnostics if parse.position(d.start)[0] >= first_case_line]
    errors = [d for d in on_case if d.effective_severity >= Severity.ERROR]
    pre_errors = [d for d in result.diagnostics if d not in on_case and
                  d.effective_severity >= Severity.ERROR]  # fmt: skip
    assert not pre_errors, [(d.code, d.message) for d in pre_errors]
    if case in MGFLIB_DEFECTS:
        assert not errors, [(d.code, d.message) for d in errors]
        assert MGFLIB_DEFECTS[case] in {d.code for d in on_case}
    elif case in CRASHES:
        assert CRASHES[case] in {d.code for d in errors}
    elif code != "0":
        assert errors, f"mgflib rejects ({code}) but we report no error"
    elif case in SPEC_ERRORS:
        assert SPEC_ERRORS[case][0] in {d.code for d in errors}, [(d.code, d.message)
                                                                  for d in errors]  # fmt: skip
    else:
        assert not errors, [(d.code, d.message) for d in errors]
