"""mgfe-lint: lint MGF / MGFE scenes from the command line or CI.

Exit codes: 0 no finding at or above `--fail-on` (default error), 1 findings (or, with `--diff`,
fixes to apply), 2 usage, configuration or internal errors, a named path that does not exist,
or no scene file in the named directories. Whatever an input file holds is a finding, never 2:
a binary file, a FIFO or a file that cannot be read is MG411; a peak list named on its own is
skipped with a note.
When the reader of the report goes away (`mgfe-lint | head`) the run ends quietly with 141, the
status of a process stopped by SIGPIPE.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import traceback
from collections import defaultdict
from collections.abc import Sequence
from typing import Any, NoReturn, TextIO

import mgfe_lsp._blas  # noqa: F401  (first: before numpy is imported)
from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.lint import report
from mgfe_lsp.lint.catalogue import load_rules, sorted_rules
from mgfe_lsp.lint.config import (
    LEVELS,
    ConfigError,
    Overrides,
    Resolver,
    check_selector,
)
from mgfe_lsp.lint.engine import FindingFix
from mgfe_lsp.lint.fixes import (
    MAX_ROUNDS,
    applicable,
    apply_edits,
    read_decoded,
    unified_diff,
    write_atomic,
)
from mgfe_lsp.lint.runner import RunOptions, RunResult, run
from mgfe_lsp.util import norm, package_version, printable
from mgfe_lsp.workspace.collect import Inputs, collect

OK, FINDINGS, ERROR = 0, 1, 2
BROKEN_PIPE = 128 + 13  # what a shell reports for a process killed by SIGPIPE


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise _UsageError(message)


class _Version(argparse.Action):
    """`--version`, looked up only when asked for (the metadata lookup costs an import)."""

    def __init__(self, option_strings: list[str], dest: str = argparse.SUPPRESS, **kw: Any) -> None:
        super().__init__(
            option_strings, dest, nargs=0, help="show program's version number and exit", **kw
        )

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:  # fmt: skip
        print(f"mgfe-lint {package_version()}")
        parser.exit()


def _list(value: str) -> list[str]:
    return [v.strip() for v in value.split(",") if v.strip()]


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="mgfe-lint",
        description="Lint MGF 2.0 / MGFE 1.0 scene files (Greg Ward's Materials and Geometry "
        "Format and the Girona extension).",
    )
    p.add_argument("paths", nargs="*", help="files or directories (default: .); - reads stdin")
    out = p.add_argument_group("output")
    out.add_argument("--format", choices=report.FORMATS, default="full",
                     help="report format (default: full)")  # fmt: skip
    out.add_argument("-o", "--output-file", help="write the report to this file")
    out.add_argument("--statistics", action="store_true", help="count findings per rule")
    out.add_argument("--color", choices=("auto", "always", "never"), default="auto")
    out.add_argument("-q", "--quiet", action="store_true", help="no summary line")
    out.add_argument(
        "--show-severity",
        choices=LEVELS,
        help="lowest severity the full and concise reports show (default: warning; the "
        "summary counts the rest; json and sarif show everything)",
    )
    out.add_argument(
        "--max-per-rule",
        type=int,
        default=report.MAX_PER_RULE,
        metavar="N",
        help=f"show at most N findings of one rule per file in the full and concise reports, "
        f"counting the rest (default: {report.MAX_PER_RULE}; 0: no limit)",
    )
    sel = p.add_argument_group("rule selection")
    sel.add_argument(
        "--select",
        type=_list,
        action="append",
        metavar="CODES",
        help="enable only these codes or prefixes (replaces the configuration)",
    )
    sel.add_argument("--extend-select", type=_list, action="append", metavar="CODES")
    sel.add_argument("--ignore", type=_list, action="append", metavar="CODES")
    sel.add_argument(
        "--fail-on", choices=LEVELS, help="lowest severity that fails the run (default: error)"
    )
    sel.add_argument("--exit-zero", action="store_true", help="exit 0 even with findings")
    sel.add_argument("--no-geometry", action="store_true", help="skip the geometry checks")
    cfg = p.add_argument_group("configuration")
    cfg.add_argument("--config", metavar="PATH", help="use this mgfe.toml or pyproject.toml")
    cfg.add_argument("--isolated", action="store_true", help="ignore all configuration files")
    cfg.add_argument(
        "--workspace-root",
        metavar="DIR",
        help="the folder scenes may name files from (default: nearest configuration or VCS root)",
    )
    cfg.add_argument(
        "--allow-outside-workspace",
        action="store_true",
        help="let includes and file paths reach outside the workspace root (also "
        "MGFE_ALLOW_OUTSIDE_WORKSPACE=1; a project's own configuration cannot)",
    )
    cfg.add_argument(
        "--show-settings",
        action="store_true",
        help="print the resolved settings for the first path and exit",
    )
    cfg.add_argument(
        "--include",
        type=_list,
        action="append",
        metavar="GLOBS",
        help="file globs collected from directories (default: *.mgf,*.mgfe)",
    )
    cfg.add_argument(
        "--exclude",
        type=_list,
        action="append",
        metavar="GLOBS",
        help="globs to skip in directories (added to the configuration's)",
    )
    cfg.add_argument(
        "--stdin-filename",
        metavar="PATH",
        help="name of the stdin input (configuration, dialect, relative includes)",
    )
    fix = p.add_argument_group("fixes")
    fix.add_argument("--fix", action="store_true", help="apply the safe fixes")
    fix.add_argument("--unsafe-fixes", action="store_true", help="also apply the unsafe fixes")
    fix.add_argument("--diff", action="store_true", help="print the fixes as a diff, write nothing")
    perf = p.add_argument_group("performance")
    perf.add_argument(
        "-j", "--jobs", type=int, default=1, help="worker processes (0: one per CPU; default 1)"
    )
    perf.add_argument("--no-cache", action="store_true", help="do not read or write the cache")
    perf.add_argument(
        "--cache-dir",
        help="cache directory (default: .mgfe_cache next to the "
        "configuration, or in the current directory)",
    )
    rules = p.add_argument_group("rules")
    rules.add_argument("--explain", metavar="CODE", help="print a rule's documentation")
    rules.add_argument("--list-rules", action="store_true", help="list every rule")
    p.add_argument("--version", action=_Version)
    return p  # fmt: skip


def _flat(values: list[list[str]] | None) -> list[str]:
    return [v for group in values or [] for v in group]


def main(argv: Sequence[str] | None = None) -> int:
    try:
        return _main(list(sys.argv[1:] if argv is None else argv))
    except _UsageError as e:
        print(f"mgfe-lint: error: {e}", file=sys.stderr)
        print("Try `mgfe-lint --help`.", file=sys.stderr)
        return ERROR
    except ConfigError as e:
        print(f"mgfe-lint: configuration error: {e}", file=sys.stderr)
        return ERROR
    except SystemExit as e:  # --help and --version
        return e.code if isinstance(e.code, int) else ERROR
    except KeyboardInterrupt:
        return ERROR
    except BrokenPipeError:
        _silence_stdout()
        return BROKEN_PIPE
    except Exception:  # noqa: BLE001 - an internal error must still exit 2 with the traceback
        print("mgfe-lint: internal error (please report it):", file=sys.stderr)
        traceback.print_exc()
        return ERROR


def _silence_stdout() -> None:
    """The reader closed the pipe: send what is still buffered nowhere, so that the interpreter's
    final flush does not print a second BrokenPipeError."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _main(argv: list[str]) -> int:
    # The rule catalogue imports every checker module: only the commands that show it, and the
    # validation of rule selectors, load it (a warm run is mostly cache reads).
    args = build_parser().parse_args(argv)
    if args.explain:
        return _explain(args.explain)
    if args.list_rules:
        for r in sorted_rules():
            print(f"{r.code}  {r.name:<34} {r.severity.label:<8} {r.summary}")
        return OK
    if args.jobs < 0:
        raise _UsageError("--jobs must be 0 (one per CPU) or more")
    if args.max_per_rule < 0:
        raise _UsageError("--max-per-rule must be 0 (no limit) or more")
    paths = args.paths or ["."]
    if paths.count("-") > 1:
        raise _UsageError("stdin (-) can be given once")

    def selectors(values: list[list[str]] | None, option: str) -> tuple[str, ...]:
        return tuple(check_selector(s, option) for s in _flat(values))

    cli = Overrides(
        select=selectors(args.select, "--select") if args.select else None,
        extend_select=selectors(args.extend_select, "--extend-select"),
        ignore=selectors(args.ignore, "--ignore"),
        exclude=tuple(_flat(args.exclude)),
        include=tuple(_flat(args.include)) if args.include else None,
        fail_on=args.fail_on,
        show_severity=args.show_severity,
        workspace_root=norm(args.workspace_root) if args.workspace_root else None,
        allow_outside_workspace=args.allow_outside_workspace
        or os.environ.get("MGFE_ALLOW_OUTSIDE_WORKSPACE", "") in ("1", "true", "yes"),
    )
    resolver = Resolver(args.config, args.isolated, cli)
    args.resolver = resolver
    cwd = norm(os.getcwd())
    if args.show_settings:
        return _show_settings(paths, args, resolver, cwd)
    stdin_text = None
    if "-" in paths:
        stdin_text = sys.stdin.buffer.read().decode("utf-8", "surrogateescape")
    inputs = collect(paths, resolver, stdin_text=stdin_text, stdin_filename=args.stdin_filename)
    for path in inputs.missing:
        print(f"mgfe-lint: error: {path}: no such file or directory", file=sys.stderr)
    if inputs.missing:
        return ERROR
    for path, reason in inputs.skipped:
        print(f"mgfe-lint: note: skipped {report.display_path(path, cwd)}: {reason}",
              file=sys.stderr)  # fmt: skip
    empty = _without_scenes(paths, inputs)
    for path in empty:
        print(f"mgfe-lint: error: {printable(path)}: no scene file (*.mgf, *.mgfe) found",
              file=sys.stderr)  # fmt: skip
    if empty:
        return ERROR
    # Resolve every configuration up front: a broken one fails the run before any work.
    for f in inputs.files:
        resolver.for_file(f)
    fail_on = resolver.fail_on(cwd)
    opts = RunOptions(
        geometry=not args.no_geometry,
        jobs=args.jobs or os.cpu_count() or 1,
        cache_dir=None if args.no_cache else _cache_dir(args, resolver, cwd),
        progress=sys.stderr.isatty() and not os.environ.get("CI"),
    )
    result = run(inputs, resolver, opts)
    for warning in resolver.warnings.values():
        print(f"mgfe-lint: warning: {warning}", file=sys.stderr)
    fixed = 0
    if args.fix or args.diff:
        result, fixed, changes = _fix_loop(inputs, resolver, opts, result, args.unsafe_fixes)
        if args.diff:
            text = "".join(
                unified_diff(report.display_path(p, cwd), before, after)
                for p, (before, after) in sorted(changes.items())
            )
            _emit(text, args.output_file)
            n = sum(1 for _ in changes)
            print(f"Would fix {fixed} problem{'s' * (fixed != 1)} in {n} file{'s' * (n != 1)}.",
                  file=sys.stderr)  # fmt: skip
            return FINDINGS if changes and not args.exit_zero else OK
        stdin_name = next(iter(inputs.overlays), None)
        for path, (_, after) in sorted(changes.items()):
            if path == stdin_name:
                continue
            decoded = read_decoded(path, {})
            write_atomic(path, decoded.encode(after))
        if stdin_name is not None and stdin_text is not None:
            # ruff's convention: the fixed source goes to stdout, the report to stderr.
            final = changes.get(stdin_name, (None, inputs.overlays[stdin_name]))[1]
            sys.stdout.write(final)
            sys.stdout.flush()
            if not args.output_file:
                _print_report(result, args, cwd, fixed, sys.stderr)
                return _exit_code(result, fail_on, args)
    _print_report(result, args, cwd, fixed)
    return _exit_code(result, fail_on, args)


def _without_scenes(paths: list[str], inputs: Inputs) -> list[str]:
    """The named paths (files or directories) that contributed no scene to check."""
    if "-" in paths and (inputs.overlays or inputs.stdin_skipped):
        paths = [p for p in paths if p != "-"]
    if "-" in paths:
        return ["-"]
    empty = []
    # A file named on its own that is not a scene (a peak list) was answered with a note.
    named_and_skipped = {f for f, _ in inputs.skipped}
    for raw in paths:
        p = norm(raw)
        under = p.rstrip("/") + "/"
        if p in named_and_skipped:
            continue
        if not any(f == p or f.startswith(under) for f in inputs.files):
            empty.append(raw)
    return empty


def _exit_code(result: RunResult, fail_on: Severity, args: argparse.Namespace) -> int:
    failing = [f for f in result.findings if f.level >= fail_on]
    return FINDINGS if failing and not args.exit_zero else OK


def _cache_dir(args: argparse.Namespace, resolver: Resolver, cwd: str) -> str:
    if args.cache_dir:
        return os.path.abspath(str(args.cache_dir))
    settings = resolver.file_settings(cwd)
    base = os.path.dirname(settings.source) if settings.source else cwd
    return os.path.join(os.path.abspath(base), ".mgfe_cache")


def _fix_loop(
    inputs: Inputs, resolver: Resolver, opts: RunOptions, result: RunResult, unsafe: bool
) -> tuple[RunResult, int, dict[str, tuple[str, str]]]:
    """Apply fixes in memory (as overlays), re-check, repeat until nothing more applies."""
    overlays = dict(inputs.overlays)
    originals: dict[str, str] = {}
    fixed = 0
    for _ in range(MAX_ROUNDS):
        by_file: defaultdict[str, list[FindingFix]] = defaultdict(list)
        for f in result.findings:
            if applicable(f, unsafe) and f.fix is not None:
                by_file[f.path].append(f.fix)
        changed = False
        for path, fixes in sorted(by_file.items()):
            if path in overlays:
                text = overlays[path]
                bom = text.startswith("\ufeff")
                body = text[1:] if bom else text
            else:
                decoded = read_decoded(path, {})
                bom, body = decoded.bom, decoded.text
            new, n = apply_edits(body, fixes)
            if n and new != body:
                originals.setdefault(path, body)
                overlays[path] = ("\ufeff" if bom else "") + new
                fixed += n
                changed = True
        if not changed:
            break
        result = run(Inputs(inputs.files, overlays), resolver, opts)
    changes = {}
    for path, before in originals.items():
        after = overlays[path]
        after = after[1:] if after.startswith("\ufeff") else after
        if after != before:
            changes[path] = (before, after)
    return result, fixed, changes


def _emit(text: str, output_file: str | None, stream: TextIO | None = None) -> None:
    if output_file:
        with open(output_file, "w", encoding="utf-8", newline="") as f:
            f.write(text)
    else:
        stream = stream or sys.stdout
        stream.write(text)
        stream.flush()


def _print_report(result: RunResult, args: argparse.Namespace, cwd: str, fixed: int,
                  stream: TextIO | None = None) -> None:  # fmt: skip
    findings = result.findings
    fmt = args.format
    to_tty = args.output_file is None and (stream or sys.stdout).isatty()
    colour = args.color == "always" or (
        args.color == "auto" and to_tty and not os.environ.get("NO_COLOR")
    )
    # People read full, concise and the GitHub annotations: they show what is worth acting on.
    show = args.resolver.show_severity(cwd)
    shown = report.select_shown(findings, show, args.max_per_rule)
    if args.statistics:
        text = report.render_statistics(findings, fmt)
    elif fmt == "full":
        text = report.render_full(shown, cwd, colour)
    elif fmt == "concise":
        text = report.render_concise(shown, cwd, colour)
    elif fmt == "json":
        text = report.render_json(findings, len(result.files), cwd)
    elif fmt == "sarif":
        text = report.render_sarif(findings, cwd, package_version())
    else:
        text = report.render_github([f for f in findings if f.level >= show], cwd)
    if fmt in ("full", "concise") and not args.quiet:
        text += report.summary_line(findings, len(result.files), fixed, shown) + "\n"
    _emit(text, args.output_file, stream)


def _explain(code: str) -> int:
    from mgfe_lsp.rules import ORIGIN, RETIRED

    rules = load_rules()
    wanted = code.strip().upper()
    if wanted in RETIRED:
        now, why = RETIRED[wanted]
        print(f"{wanted} is retired: {why}; it is reported as {now} now.\n")
        wanted = now
    rule = rules.get(wanted)
    if rule is None:
        by_name = {r.name: r for r in rules.values()}
        rule = by_name.get(code.strip())
    if rule is None:
        print(f"mgfe-lint: error: unknown rule `{code}` (see --list-rules)", file=sys.stderr)
        return ERROR
    print(rule.doc().rstrip("\n"))
    module = ORIGIN[rule.code]
    print(f"\nDeclared in `{module}` ({module.replace('.', '/')}.py).")
    return OK


def _show_settings(paths: list[str], args: argparse.Namespace, resolver: Resolver,
                   cwd: str) -> int:  # fmt: skip
    first = paths[0]
    shown_path = norm(args.stdin_filename or "stdin.mgf") if first == "-" else norm(first)
    # For a directory: the settings of a scene directly inside it.
    target = f"{shown_path}/scene.mgf" if os.path.isdir(shown_path) else shown_path
    settings = resolver.for_file(target).as_dict()
    shown = {"file": report.display_path(shown_path, cwd) or ".", **settings}
    shown["fail-on"] = Severity.parse(shown["fail-on"]).label
    shown["show-severity"] = Severity.parse(shown["show-severity"]).label
    shown["config"] = report.display_path(shown["config"], cwd) if shown["config"] else None
    print(json.dumps(shown, indent=2))
    return OK


if __name__ == "__main__":
    raise SystemExit(main())
