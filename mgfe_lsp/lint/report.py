"""Output formats: full (code frames), concise, json, sarif (2.1.0) and github (annotations).

Every format uses 1-based lines and columns (columns count code points); end columns are
exclusive, as in SARIF. Paths are shown relative to the current directory when under it.

The terminal formats (full, concise) and the GitHub annotations show the findings at or above
`--show-severity` (default: warning) and at most `--max-per-rule` findings of one rule in one
file; the summary counts what they leave out. JSON and SARIF always hold every finding. Scene
text in messages and code frames passes through `printable`: control characters, bidi
overrides and bytes that were not UTF-8 are spelled out, so the output is always valid UTF-8.
"""

from __future__ import annotations

import json
import os
import re
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import lru_cache
from json.encoder import encode_basestring, encode_basestring_ascii
from pathlib import Path, PurePosixPath
from typing import Any
from urllib.parse import quote

from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.lint.catalogue import sorted_rules
from mgfe_lsp.lint.engine import Finding, Location
from mgfe_lsp.util import printable

FORMATS = ("full", "concise", "json", "sarif", "github")
#: GitHub displays at most this many annotations per level per step (actions/toolkit #734).
GITHUB_CAP = 10
_SARIF_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "note",
                Severity.HINT: "note"}  # fmt: skip
_GITHUB_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "notice",
                 Severity.HINT: "notice"}  # fmt: skip
_COLOURS = {Severity.ERROR: "31", Severity.WARNING: "33", Severity.INFO: "36", Severity.HINT: "2"}


#: Findings of one rule in one file shown by the terminal formats before the rest are counted.
MAX_PER_RULE = 10
_SURROGATE = re.compile("[\ud800-\udfff]")


def _relative(path: str, cwd: str) -> str:
    try:
        return PurePosixPath(path).relative_to(cwd).as_posix()
    except ValueError:
        return path


@lru_cache(maxsize=4096)  # every finding shows its path: a few files, thousands of findings
def display_path(path: str, cwd: str) -> str:
    return printable(_relative(path, cwd))


def valid_utf8(text: str) -> str:
    """JSON text with any lone surrogate (a byte that was not UTF-8, say in a fix's replacement
    text) written as a `\\udcXX` escape: the text then always encodes as UTF-8."""
    if text.isascii():
        return text
    return _SURROGATE.sub(lambda m: f"\\u{ord(m.group()):04x}", text)


@dataclass
class Shown:
    """What a terminal report shows: the findings, and what it leaves out."""

    findings: list[Finding]
    #: id of the last shown finding of a capped (file, rule) group -> how many more there are
    more: dict[int, int] = field(default_factory=dict)
    hidden: Counter[str] = field(default_factory=Counter)  # severity label -> count below
    show: Severity = Severity.WARNING
    capped: int = 0


def select_shown(findings: list[Finding], show: Severity = Severity.WARNING,
                 cap: int = MAX_PER_RULE) -> Shown:  # fmt: skip
    """The findings at or above `show`, at most `cap` per (file, rule) (0: no cap)."""
    out = Shown([], show=show)
    per_group: Counter[tuple[str, str]] = Counter()
    last: dict[tuple[str, str], Finding] = {}
    for f in findings:
        if f.level < show:
            out.hidden[f.level.label] += 1
            continue
        key = (f.path, f.code)
        per_group[key] += 1
        if cap and per_group[key] > cap:
            out.more[id(last[key])] = out.more.get(id(last[key]), 0) + 1
            out.capped += 1
            continue
        last[key] = f
        out.findings.append(f)
    return out


def counts(findings: Iterable[Finding]) -> dict[str, int]:
    c = Counter(f.level.label for f in findings)
    return {s.label: c.get(s.label, 0) for s in sorted(Severity, reverse=True)}


class Style:
    def __init__(self, colour: bool) -> None:
        self.colour = colour

    def __call__(self, code: str, text: str) -> str:
        return f"\x1b[{code}m{text}\x1b[0m" if self.colour else text


# ------------------------------------------------------------------ full / concise
def _display(text: str) -> str:
    """Scene text as a code frame shows it: tabs as 4 spaces, unsafe characters escaped."""
    return printable(text.replace("\t", "    ") if "\t" in text else text)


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
        # Escapes widen the text: carets are placed on the displayed pieces.
        shown = _display(text)
        da = len(_display(text[:a]))
        db = da + len(_display(text[a : min(b, len(text))]))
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


def _more(f: Finding, n: int, cwd: str) -> str:
    return (f"{display_path(f.path, cwd)}: {n} more {f.code} ({f.name}) in this file not shown "
            "(--max-per-rule 0 shows all)")  # fmt: skip


def render_full(findings: list[Finding] | Shown, cwd: str, colour: bool = False) -> str:
    shown = findings if isinstance(findings, Shown) else Shown(findings)
    style = Style(colour)
    out: list[str] = []
    for f in shown.findings:
        sev = style(_COLOURS[f.level] + ";1", f.level.label)
        head = f"{style('1', _where(f, cwd))}: {style('1', f.code)} {sev}: {printable(f.message)}"
        out.append(head)
        out += _frame(f, style)
        for r in f.related:
            out.append(f"  = {printable(r.message or 'see')}: {_where(r, cwd)}")
        for path, line in reversed(f.chain):
            out.append(f"  = included from {display_path(path, cwd)}:{line + 1}")
        if f.fix is not None:
            kind = "fix" if f.fix.safe else "unsafe fix (--unsafe-fixes)"
            out.append(f"  = {kind}: {printable(f.fix.title)}")
        out.append("")
        n = shown.more.get(id(f))
        if n:
            out += [style("2", _more(f, n, cwd)), ""]
    return "\n".join(out)


def render_concise(findings: list[Finding] | Shown, cwd: str, colour: bool = False) -> str:
    shown = findings if isinstance(findings, Shown) else Shown(findings)
    style = Style(colour)
    lines = []
    for f in shown.findings:
        code = style(_COLOURS[f.level], f.code)
        lines.append(f"{_where(f, cwd)}: {code} {printable(f.message)}")
        n = shown.more.get(id(f))
        if n:
            lines.append(style("2", _more(f, n, cwd)))
    return "\n".join(lines) + ("\n" if lines else "")


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'s' * (n != 1 and word in ('error', 'warning', 'hint', 'problem'))}"


def summary_line(findings: list[Finding], nfiles: int, fixed: int = 0,
                 shown: Shown | None = None) -> str:  # fmt: skip
    """The last line of a terminal report; with `shown`, it also counts what was left out."""
    files = f"{nfiles} file{'s' * (nfiles != 1)}"
    fixed_note = f" ({fixed} fixed)" if fixed else ""
    hidden = shown.hidden if shown is not None else Counter()
    visible = [f for f in findings if shown is None or f.level >= shown.show]
    if not visible:
        head = f"All checks passed ({files}){fixed_note}"
        if hidden:
            head = f"No {_level_words(shown)} ({files}){fixed_note}"
    else:
        c = counts(visible)
        parts = ", ".join(_plural(n, k) for k, n in c.items() if n)
        head = f"Found {_plural(len(visible), 'problem')} ({parts}) in {files}{fixed_note}"
    fixable = sum(1 for f in visible if f.fix is not None and f.fix.safe)
    tail = f"; {fixable} fixable with --fix" if fixable else ""
    if hidden and shown is not None:
        notes = " and ".join(_plural(n, k) for k, n in counts_of(hidden).items() if n)
        lowest = min((Severity.parse(k) for k in hidden), default=shown.show)
        tail += f"; {notes} not shown (--show-severity {lowest.label} shows them)"
    return f"{head}{tail}."


def counts_of(by_label: Counter[str]) -> dict[str, int]:
    return {s.label: by_label.get(s.label, 0) for s in sorted(Severity, reverse=True)}


def _level_words(shown: Shown | None) -> str:
    levels = [s.label for s in sorted(Severity, reverse=True) if shown and s >= shown.show]
    return " or ".join(f"{w}s" if w in ("error", "warning", "hint") else w for w in levels)


# ------------------------------------------------------------------ json
def _loc(path: str, line: int, col: int, end_line: int, end_col: int, cwd: str) -> dict[str, Any]:
    return {"file": display_path(path, cwd), "line": line + 1, "column": col + 1,
            "end_line": end_line + 1, "end_column": end_col + 1}  # fmt: skip


def finding_json(f: Finding, cwd: str) -> dict[str, Any]:
    d = _loc(f.path, f.line, f.col, f.end_line, f.end_col, cwd)
    d |= {"severity": f.level.label, "code": f.code, "name": f.name,
          "message": printable(f.message)}  # fmt: skip
    d["related"] = [
        _loc(r.path, r.line, r.col, r.end_line, r.end_col, cwd)
        | {"message": printable(r.message) if r.message else r.message}
        for r in f.related
    ]
    d["included_from"] = [{"file": display_path(p, cwd), "line": ln + 1} for p, ln in f.chain]
    d["fix"] = None
    if f.fix is not None:
        d["fix"] = {
            "title": printable(f.fix.title),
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
    return valid_utf8(f'{{\n  "diagnostics": {diagnostics},\n  "summary": {summary}\n}}\n')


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
        f'\n      "message": {enc(printable(f.message))}{nested}\n    }}'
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
    rel = _relative(path, cwd)
    if rel == path:
        return Path(path).as_uri()
    return rel if printable(rel) == rel else quote(os.fsencode(rel))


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
            "message": {"text": printable(f.message)},
            "locations": [_physical(f.path, _region(f.line, f.col, f.end_line, f.end_col), cwd)],
        }
        related: list[dict[str, Any]] = []
        for r in f.related:
            loc = _physical(r.path, _region(r.line, r.col, r.end_line, r.end_col), cwd)
            text = printable(r.message or "see")
            related.append(loc | {"id": len(related) + 1, "message": {"text": text}})
        for path, line in f.chain:
            loc = _physical(path, {"startLine": line + 1, "startColumn": 1}, cwd)
            related.append(loc | {"id": len(related) + 1, "message": {"text": "included here"}})
        if related:
            res["relatedLocations"] = related
        if f.fix is not None:
            title = printable(f.fix.title) + ("" if f.fix.safe else " (unsafe)")
            res["fixes"] = [{
                "description": {"text": title},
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
    # ASCII escapes throughout: always valid UTF-8, whatever bytes the scene held.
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
        msg = f"{f.code} {printable(f.message)}"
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
