"""Output formats: full (code frames), concise, json, sarif (2.1.0) and github (annotations).

Every format uses 1-based lines and columns (columns count code points); end columns are
exclusive, as in SARIF. Paths are shown relative to the current directory when under it.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable
from functools import lru_cache
from json.encoder import encode_basestring, encode_basestring_ascii
from pathlib import Path, PurePosixPath
from typing import Any

from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.lint.catalogue import sorted_rules
from mgfe_lsp.lint.engine import Finding, Location

FORMATS = ("full", "concise", "json", "sarif", "github")
#: GitHub displays at most this many annotations per level per step (actions/toolkit #734).
GITHUB_CAP = 10
_SARIF_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "note",
                Severity.HINT: "note"}  # fmt: skip
_GITHUB_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "notice",
                 Severity.HINT: "notice"}  # fmt: skip
_COLOURS = {Severity.ERROR: "31", Severity.WARNING: "33", Severity.INFO: "36", Severity.HINT: "2"}


@lru_cache(maxsize=4096)  # every finding shows its path: a few files, thousands of findings
def display_path(path: str, cwd: str) -> str:
    try:
        return PurePosixPath(path).relative_to(cwd).as_posix()
    except ValueError:
        return path


def counts(findings: Iterable[Finding]) -> dict[str, int]:
    c = Counter(f.level.label for f in findings)
    return {s.label: c.get(s.label, 0) for s in sorted(Severity, reverse=True)}


class Style:
    def __init__(self, colour: bool) -> None:
        self.colour = colour

    def __call__(self, code: str, text: str) -> str:
        return f"\x1b[{code}m{text}\x1b[0m" if self.colour else text


# ------------------------------------------------------------------ full / concise
def _expand(line: str, col: int) -> tuple[str, int]:
    """Tabs as 4 spaces so the caret lines up; returns the display line and column."""
    if "\t" not in line:
        return line, col
    return line.replace("\t", "    "), col + 3 * line[:col].count("\t")


def _frame(f: Finding, style: Style) -> list[str]:
    if not f.source:
        return []
    last = f.line + len(f.source) - 1
    width = len(str(last + 1))
    bar = style("34", " " * width + " |")
    out = [bar]
    for k, text in enumerate(f.source):
        ln = f.line + k
        a = f.col if ln == f.line else 0
        b = f.end_col if ln == f.end_line else len(text)
        shown, da = _expand(text, a)
        _, db = _expand(text, min(b, len(text)))
        out.append(style("34", f"{ln + 1:>{width}} |") + (" " + shown if shown else ""))
        if ln <= f.end_line:
            carets = "^" * max(db - da, 1 if ln == f.line else 0)
            if carets:
                out.append(bar + " " + " " * da + style(_COLOURS[f.level], carets))
    if f.end_line > last:
        out.append(style("34", " " * width + " ...") + f" (to line {f.end_line + 1})")
    return out


def _where(loc: Location | Finding, cwd: str) -> str:
    return f"{display_path(loc.path, cwd)}:{loc.line + 1}:{loc.col + 1}"


def render_full(findings: list[Finding], cwd: str, colour: bool = False) -> str:
    style = Style(colour)
    out: list[str] = []
    for f in findings:
        sev = style(_COLOURS[f.level] + ";1", f.level.label)
        head = f"{style('1', _where(f, cwd))}: {style('1', f.code)} {sev}: {f.message}"
        out.append(head)
        out += _frame(f, style)
        for r in f.related:
            out.append(f"  = {r.message or 'see'}: {_where(r, cwd)}")
        for path, line in reversed(f.chain):
            out.append(f"  = included from {display_path(path, cwd)}:{line + 1}")
        if f.fix is not None:
            kind = "fix" if f.fix.safe else "unsafe fix (--unsafe-fixes)"
            out.append(f"  = {kind}: {f.fix.title}")
        out.append("")
    return "\n".join(out)


def render_concise(findings: list[Finding], cwd: str, colour: bool = False) -> str:
    style = Style(colour)
    lines = [f"{_where(f, cwd)}: {style(_COLOURS[f.level], f.code)} {f.message}" for f in findings]
    return "\n".join(lines) + ("\n" if lines else "")


def summary_line(findings: list[Finding], nfiles: int, fixed: int = 0) -> str:
    c = counts(findings)
    fixed_note = f" ({fixed} fixed)" if fixed else ""
    if not findings:
        return f"All checks passed ({nfiles} file{'s' * (nfiles != 1)}){fixed_note}."
    parts = ", ".join(f"{n} {k}{'s' * (n != 1 and k in ('error', 'warning', 'hint'))}"
                      for k, n in c.items() if n)  # fmt: skip
    fixable = sum(1 for f in findings if f.fix is not None and f.fix.safe)
    tail = f"; {fixable} fixable with --fix" if fixable else ""
    return (f"Found {len(findings)} problem{'s' * (len(findings) != 1)} ({parts}) in "
            f"{nfiles} file{'s' * (nfiles != 1)}{fixed_note}{tail}.")  # fmt: skip


# ------------------------------------------------------------------ json
def _loc(path: str, line: int, col: int, end_line: int, end_col: int, cwd: str) -> dict[str, Any]:
    return {"file": display_path(path, cwd), "line": line + 1, "column": col + 1,
            "end_line": end_line + 1, "end_column": end_col + 1}  # fmt: skip


def finding_json(f: Finding, cwd: str) -> dict[str, Any]:
    d = _loc(f.path, f.line, f.col, f.end_line, f.end_col, cwd)
    d |= {"severity": f.level.label, "code": f.code, "name": f.name, "message": f.message}
    d["related"] = [
        _loc(r.path, r.line, r.col, r.end_line, r.end_col, cwd) | {"message": r.message}
        for r in f.related
    ]
    d["included_from"] = [{"file": display_path(p, cwd), "line": ln + 1} for p, ln in f.chain]
    d["fix"] = None
    if f.fix is not None:
        d["fix"] = {
            "title": f.fix.title,
            "safe": f.fix.safe,
            "edits": [
                {
                    "line": a + 1,
                    "column": b + 1,
                    "end_line": c + 1,
                    "end_column": e + 1,
                    "new_text": text,
                }  # fmt: skip
                for (_, _, text), (a, b, c, e) in zip(f.fix.edits, f.fix.positions, strict=True)
            ],
        }
    return d


def json_report(findings: list[Finding], nfiles: int, cwd: str) -> dict[str, Any]:
    return {
        "diagnostics": [finding_json(f, cwd) for f in findings],
        "summary": {"files": nfiles, **counts(findings)},
    }


def render_json(findings: list[Finding], nfiles: int, cwd: str) -> str:
    """`json.dumps(json_report(...), indent=2, ensure_ascii=False)`, written out per finding
    from a template (tests/lint compares the two): the generic encoder was the slowest part of
    a report with thousands of findings."""
    enc = encode_basestring
    body = ",".join(_finding_text(f, cwd, enc) for f in findings)
    summary = dumps_indented({"files": nfiles, **counts(findings)}, ensure_ascii=False)
    diagnostics = f"[{body}\n  ]" if findings else "[]"
    summary = summary.replace("\n", "\n  ")
    return f'{{\n  "diagnostics": {diagnostics},\n  "summary": {summary}\n}}\n'


def _finding_text(f: Finding, cwd: str, enc: Any) -> str:
    """One element of the `diagnostics` array, as indent=2 JSON at depth 2."""
    d = finding_json(f, cwd) if f.related or f.chain or f.fix is not None else None
    nested = ""
    if d is not None:  # rare: the generic writer, re-indented to this depth
        for key in ("related", "included_from", "fix"):
            text = dumps_indented(d[key], ensure_ascii=False).replace("\n", "\n      ")
            nested += f',\n      "{key}": {text}'
    else:
        nested = ',\n      "related": [],\n      "included_from": [],\n      "fix": null'
    return (
        f'\n    {{\n      "file": {enc(display_path(f.path, cwd))},\n      "line": {f.line + 1},'
        f'\n      "column": {f.col + 1},\n      "end_line": {f.end_line + 1},'
        f'\n      "end_column": {f.end_col + 1},\n      "severity": {enc(f.level.label)},'
        f'\n      "code": {enc(f.code)},\n      "name": {enc(f.name)},'
        f'\n      "message": {enc(f.message)}{nested}\n    }}'
    )


# ------------------------------------------------------------------ indented JSON, fast
def dumps_indented(obj: Any, ensure_ascii: bool = True) -> str:
    """`json.dumps(obj, indent=2, ensure_ascii=...)`, byte for byte, about three times faster.

    With `indent` the standard library drops its C encoder for a generator per container; a
    report of 10k findings spent longer being printed than being linted. Anything but plain
    JSON types (str keys, str/int/float/bool/None, lists/tuples, dicts) falls back to `json`.
    """
    parts: list[str] = []
    try:
        _emit(obj, parts, "\n", encode_basestring_ascii if ensure_ascii else encode_basestring)
    except _NotPlain:
        return json.dumps(obj, indent=2, ensure_ascii=ensure_ascii)
    return "".join(parts)


class _NotPlain(Exception):
    pass


def _emit(o: Any, out: list[str], nl: str, enc: Any) -> None:
    t = type(o)
    if t is str:
        out.append(enc(o))
    elif t is dict:
        if not o:
            out.append("{}")
            return
        inner = nl + "  "
        first = True
        for k, v in o.items():
            if type(k) is not str:
                raise _NotPlain
            out.append(("{" if first else ",") + inner + enc(k) + ": ")
            first = False
            _emit(v, out, inner, enc)
        out.append(nl + "}")
    elif t is list or t is tuple:
        if not o:
            out.append("[]")
            return
        inner = nl + "  "
        first = True
        for v in o:
            out.append(("[" if first else ",") + inner)
            first = False
            _emit(v, out, inner, enc)
        out.append(nl + "]")
    elif o is None:
        out.append("null")
    elif o is True:
        out.append("true")
    elif o is False:
        out.append("false")
    elif t is int:
        out.append(int.__repr__(o))
    elif t is float and o == o and o not in (float("inf"), float("-inf")):
        out.append(float.__repr__(o))
    else:  # NaN, infinities, subclasses, other types: the standard library's rules
        raise _NotPlain


# ------------------------------------------------------------------ sarif
def _uri(path: str, cwd: str) -> str:
    shown = display_path(path, cwd)
    return shown if shown != path else Path(path).as_uri()


def _region(line: int, col: int, end_line: int, end_col: int) -> dict[str, int]:
    # SARIF columns are 1-based and must be >= 1 (code scanning rejects 0).
    return {"startLine": line + 1, "startColumn": col + 1, "endLine": end_line + 1,
            "endColumn": max(end_col + 1, 1)}  # fmt: skip


def _physical(path: str, region: dict[str, int], cwd: str) -> dict[str, Any]:
    return {"physicalLocation": {"artifactLocation": {"uri": _uri(path, cwd)}, "region": region}}


def sarif_report(findings: list[Finding], cwd: str, tool_version: str) -> dict[str, Any]:
    rules = sorted_rules()
    index = {r.code: i for i, r in enumerate(rules)}
    driver = {
        "name": "mgfe-lint",
        "version": tool_version,
        "rules": [
            {
                "id": r.code,
                "name": r.name,
                "shortDescription": {"text": r.summary},
                "fullDescription": {"text": " ".join(r.explanation.split()) or r.summary},
                "help": {"text": r.doc(), "markdown": r.doc()},
                "defaultConfiguration": {"level": _SARIF_LEVEL[r.severity]},
                "properties": {"tags": list(r.tags)} if r.tags else {},
            }
            for r in rules
        ],
    }
    results = []
    for f in findings:
        res: dict[str, Any] = {
            "ruleId": f.code,
            "ruleIndex": index[f.code],
            "level": _SARIF_LEVEL[f.level],
            "message": {"text": f.message},
            "locations": [_physical(f.path, _region(f.line, f.col, f.end_line, f.end_col), cwd)],
        }
        related = []
        for r in f.related:
            loc = _physical(r.path, _region(r.line, r.col, r.end_line, r.end_col), cwd)
            related.append(loc | {"id": len(related) + 1, "message": {"text": r.message or "see"}})
        for path, line in f.chain:
            loc = _physical(path, {"startLine": line + 1, "startColumn": 1}, cwd)
            related.append(loc | {"id": len(related) + 1, "message": {"text": "included here"}})
        if related:
            res["relatedLocations"] = related
        if f.fix is not None:
            res["fixes"] = [{
                "description": {"text": f.fix.title + ("" if f.fix.safe else " (unsafe)")},
                "artifactChanges": [{
                    "artifactLocation": {"uri": _uri(f.path, cwd)},
                    "replacements": [
                        {"deletedRegion": _region(*p), "insertedContent": {"text": text}}
                        for (_, _, text), p in zip(f.fix.edits, f.fix.positions, strict=True)
                    ],
                }],
            }]  # fmt: skip
        results.append(res)
    return {
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [
            {"tool": {"driver": driver}, "results": results, "columnKind": "unicodeCodePoints"}
        ],  # fmt: skip
    }


def render_sarif(findings: list[Finding], cwd: str, tool_version: str) -> str:
    return dumps_indented(sarif_report(findings, cwd, tool_version)) + "\n"


# ------------------------------------------------------------------ github
def gh_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def gh_property(text: str) -> str:
    return gh_data(text).replace(":", "%3A").replace(",", "%2C")


def render_github(findings: list[Finding], cwd: str) -> str:
    out = []
    for f in findings:
        props = [f"file={gh_property(display_path(f.path, cwd))}", f"line={f.line + 1}"]
        if f.line == f.end_line:  # GitHub rejects col/endColumn on multi-line ranges
            props += [f"col={f.col + 1}", f"endColumn={max(f.end_col + 1, f.col + 1)}"]
        props += [f"endLine={f.end_line + 1}", f"title={gh_property(f.code)}"]
        msg = f"{f.code} {f.message}"
        for path, line in reversed(f.chain):
            msg += f"\nincluded from {display_path(path, cwd)}:{line + 1}"
        out.append(f"::{_GITHUB_LEVEL[f.level]} {','.join(props)}::{gh_data(msg)}")
    per_level = Counter(_GITHUB_LEVEL[f.level] for f in findings)
    over = {lvl: n for lvl, n in per_level.items() if n > GITHUB_CAP}
    if over:
        total = ", ".join(f"{n} {lvl}" for lvl, n in sorted(over.items()))
        note = (f"{total} annotations: GitHub shows at most {GITHUB_CAP} per level in a step; "
                "every finding is listed in this log (or use --format sarif)")  # fmt: skip
        out.append(f"::notice title=mgfe-lint::{gh_data(note)}")
    return "\n".join(out) + ("\n" if out else "")


# ------------------------------------------------------------------ statistics
def statistics(findings: list[Finding]) -> list[dict[str, Any]]:
    c = Counter(f.code for f in findings)
    names = {f.code: f.name for f in findings}  # from the findings: no rule module is imported
    fixable = Counter(f.code for f in findings if f.fix is not None and f.fix.safe)
    rows = sorted(c.items(), key=lambda kv: (-kv[1], kv[0]))
    return [{"code": code, "name": names[code], "count": n, "fixable": fixable[code]}
            for code, n in rows]  # fmt: skip


def render_statistics(findings: list[Finding], fmt: str) -> str:
    rows = statistics(findings)
    if fmt in ("json", "sarif"):
        return dumps_indented(rows) + "\n"
    width = max((len(str(r["count"])) for r in rows), default=1)
    lines = [f"{r['count']:>{width}}  {r['code']}  {r['name']}"
             + (f"  ({r['fixable']} fixable)" if r["fixable"] else "") for r in rows]  # fmt: skip
    return "\n".join(lines) + ("\n" if lines else "")
