"""mgfe-fmt command line: format files, directories (default: .) or stdin; check, diff, range,
force.

Files are collected as mgfe-lint collects them (one collector: the same include and exclude
settings, `.MGF` whatever its case, peak lists and binary files skipped), and the configuration
is validated as mgfe-lint validates it (an unknown key is an error, exit 2).

Exit codes: 0 fine, 1 `--check` or `--diff` found files to reformat, 2 usage, configuration or
syntax errors, a file it cannot format (binary, a FIFO or device, unreadable: never opened for a
blocking read), or no scene file in the named paths, 3 a safety check refused a result (nothing
was written).
"""

from __future__ import annotations

import argparse
import difflib
import os
import sys
import tempfile
from itertools import accumulate
from pathlib import Path

import mgfe_lsp._blas  # noqa: F401  (first: before numpy is imported)
import mgfe_lsp.lint.config as lint_config
from mgfe_lsp.fmt import FormatError, FormatOptions, SyntaxErrorsFound, format_range, format_text
from mgfe_lsp.fmt.config import ConfigCache, ConfigError, options_with
from mgfe_lsp.fmt.safety import UnsafeFormatError
from mgfe_lsp.syntax.parser import parse, physical_lines
from mgfe_lsp.util import looks_binary, norm, printable
from mgfe_lsp.workspace import files as safe_files
from mgfe_lsp.workspace.collect import collect

OK, CHANGED, ERROR, UNSAFE = 0, 1, 2, 3
BROKEN_PIPE = 128 + 13


def _indent(value: str) -> int | str:
    if value == "tab":
        return value
    try:
        return int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a number of spaces or 'tab', not {value!r}"
        ) from None


def _range(value: str) -> tuple[int, int]:
    try:
        a, b = value.split(":")
        start, end = int(a), int(b)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:END lines, not {value!r}") from None
    if start < 1 or end < start:
        raise argparse.ArgumentTypeError(f"need 1 <= START <= END, not {value!r}")
    return start, end


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="mgfe-fmt",
        description="Format MGF / MGFE scene files without changing what they mean.",
    )
    p.add_argument(
        "paths", nargs="*", help="files or directories (*.mgf, *.mgfe; default: .); - for stdin"
    )
    p.add_argument("--check", action="store_true", help="exit 1 if any file would change")
    p.add_argument(
        "--diff", action="store_true", help="print a unified diff, write nothing; exit 1 on changes"
    )
    p.add_argument("--range", type=_range, metavar="START:END", help="1-based lines to format")
    p.add_argument("--force", action="store_true", help="format despite syntax errors")
    p.add_argument("--normalize-numbers", action="store_true", default=None, help="respell numbers")
    p.add_argument("--indent", type=_indent, help="spaces per level, or 'tab'")
    p.add_argument("--width", type=int, help="line width for wrapping long entities")
    p.add_argument("--max-blank-lines", type=int, help="longest run of blank lines kept")
    p.add_argument("--config", type=Path, help="use this mgfe.toml / pyproject.toml")
    p.add_argument("--stdin-filename", help="file name for stdin (dialect and configuration)")
    p.add_argument("-q", "--quiet", action="store_true", help="report only errors")
    return p


def overrides_from(args: argparse.Namespace) -> dict[str, object]:
    """Options given on the command line (None: not given, the configuration decides)."""
    return {
        "indent": args.indent,
        "width": args.width,
        "max_blank_lines": args.max_blank_lines,
        "normalize_numbers": args.normalize_numbers,
        "force": args.force or None,
    }


def _err(msg: str) -> None:
    print(msg, file=sys.stderr)


def _write_stdout(text: str) -> None:
    data = text.encode("utf-8", "surrogateescape")
    buf = getattr(sys.stdout, "buffer", None)
    if buf is None:
        sys.stdout.write(text)
        return
    sys.stdout.flush()
    buf.write(data)
    buf.flush()


def _read_stdin() -> str:
    buf = getattr(sys.stdin, "buffer", None)
    data = buf.read() if buf is not None else sys.stdin.read().encode("utf-8", "surrogateescape")
    return data.decode("utf-8", "surrogateescape")


def write_atomic(path: Path, text: str) -> None:
    """Write via a temporary file in the same directory and `os.replace`, keeping the mode."""
    data = text.encode("utf-8", "surrogateescape")
    mode = path.stat().st_mode & 0o7777 if path.exists() else None
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".fmt", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _shown(path: str) -> str:
    """A collected (absolute) path as the messages show it: relative to the current directory
    when under it, with unsafe characters escaped."""
    rel = os.path.relpath(path)
    return printable(path if rel.startswith("..") else rel)


def _offsets(text: str, lines: tuple[int, int]) -> tuple[int, int]:
    starts = [0, *accumulate(map(len, physical_lines(text)))]
    start = starts[min(lines[0] - 1, len(starts) - 1)]
    end = starts[min(lines[1], len(starts) - 1)]
    return start, end


def _report_syntax(name: str, text: str, e: SyntaxErrorsFound) -> None:
    result = e.result or parse(text, path=name)
    for d in e.diagnostics:
        line, col = result.position(d.start)
        _err(f"{name}:{line + 1}:{col + 1}: {d.code} {d.message}")
    _err(f"{name}: not formatted: syntax errors (use --force to format the rest)")


def _unified(name: str, old: str, new: str) -> str:
    a = [ln if ln.endswith(("\n", "\r")) else ln + "\n" for ln in physical_lines(old)]
    b = [ln if ln.endswith(("\n", "\r")) else ln + "\n" for ln in physical_lines(new)]
    return "".join(difflib.unified_diff(a, b, f"{name} (original)", f"{name} (formatted)"))


def _format_one(
    name: str, text: str, args: argparse.Namespace, options: FormatOptions, path: str | None = None
) -> tuple[int, str]:
    """(exit code, new text) for one document; `path` decides the dialect (default: name)."""
    path = name if path is None else path
    try:
        if args.range is not None:
            start, end = _offsets(text, args.range)
            new = format_range(text, start, end, options, path=path)
        else:
            new = format_text(text, options, path=path)
    except SyntaxErrorsFound as e:
        _report_syntax(name, text, e)
        return ERROR, text
    except UnsafeFormatError as e:
        _err(f"{name}: error: {e}")
        return UNSAFE, text
    except FormatError as e:  # pragma: no cover - no other kinds today
        _err(f"{name}: error: {e}")
        return ERROR, text
    return OK, new


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(argv)
    except lint_config.ConfigError as e:
        _err(f"mgfe-fmt: configuration error: {e}")
        return ERROR
    except BrokenPipeError:  # `mgfe-fmt --diff | head`: end quietly, as a SIGPIPE would
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError, AttributeError):
            pass
        return BROKEN_PIPE


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse exits on --help (0) and on usage errors (2)
        return int(e.code or 0)
    if not args.paths:
        args.paths = ["."]
    stdin = "-" in args.paths
    if stdin and len(args.paths) > 1:
        _err("mgfe-fmt: error: - (stdin) cannot be combined with other paths")
        return ERROR
    if args.config is not None and not args.config.is_file():
        _err(f"mgfe-fmt: error: configuration file {args.config} not found")
        return ERROR
    overrides = overrides_from(args)
    configs = ConfigCache(args.config.resolve() if args.config else None)
    # mgfe-lint's reading of the same files: it validates every key and holds the file globs.
    resolver = lint_config.Resolver(str(args.config) if args.config else None)

    def options_for(path: Path) -> FormatOptions:
        _, base = configs.for_file(path)
        return options_with(base, overrides)

    if stdin:
        name = args.stdin_filename or "-"
        resolver.for_file(Path(args.stdin_filename or "stdin.mgf").resolve().as_posix())
        try:
            options = options_for(Path(args.stdin_filename or "stdin.mgf"))
        except (ConfigError, ValueError) as e:
            _err(f"mgfe-fmt: configuration error: {e}")
            return ERROR
        text = _read_stdin()
        code, new = _format_one(
            args.stdin_filename or "<stdin>", text, args, options, args.stdin_filename or ""
        )
        if code != OK:
            return code
        if args.check or args.diff:
            if args.diff and new != text:
                _write_stdout(_unified(name, text, new))
            return CHANGED if args.check and new != text else OK
        _write_stdout(new)
        return OK

    inputs = collect(args.paths, resolver)
    worst = OK
    for m in inputs.missing:
        _err(f"mgfe-fmt: error: {printable(m)}: no such file or directory")
        worst = ERROR
    for path, reason in inputs.skipped:
        _err(f"mgfe-fmt: note: skipped {_shown(path)}: {reason}")
    # Every configuration is read before any file is written: a broken one changes nothing.
    for path in inputs.files:
        resolver.for_file(path)
    named = [p for p in args.paths if p not in inputs.missing]
    skipped_files = {f for f, _ in inputs.skipped}  # a peak list named on its own: noted
    for p in named:
        base = norm(p)
        if base in skipped_files:
            continue
        if not any(f == base or f.startswith(base.rstrip("/") + "/") for f in inputs.files):
            _err(f"mgfe-fmt: error: {printable(p)}: no scene file (*.mgf, *.mgfe) found")
            worst = ERROR
    files = [Path(f) for f in inputs.files]
    if args.range is not None and len(files) != 1:
        _err("mgfe-fmt: error: --range needs exactly one file")
        return ERROR
    changed = unchanged = 0
    skipped = len(inputs.skipped)
    for f in files:
        shown = _shown(f.as_posix())
        try:
            options = options_for(f)
        except (ConfigError, ValueError) as e:
            _err(f"mgfe-fmt: configuration error: {e}")
            worst = max(worst, ERROR)
            skipped += 1
            continue
        # Regular files only, size-capped: a FIFO or `/dev/zero` named here must not hang.
        data = safe_files.read_bytes(f.as_posix())
        if isinstance(data, bytes) and looks_binary(data[:8192]):
            data = safe_files.Refusal(safe_files.UNREADABLE, safe_files.NOT_TEXT)
        if isinstance(data, safe_files.Refusal):
            _err(f"mgfe-fmt: error: {shown}: {data.message}")
            worst = max(worst, ERROR)
            skipped += 1
            continue
        text = data.decode("utf-8", "surrogateescape")
        code, new = _format_one(shown, text, args, options, f.as_posix())
        worst = max(worst, code)
        if code != OK:
            skipped += 1
            continue
        if new == text:
            unchanged += 1
            continue
        changed += 1
        if args.diff:
            _write_stdout(_unified(shown, text, new))
        if args.check or args.diff:
            worst = max(worst, CHANGED)
            if args.check and not args.quiet:
                _err(f"would reformat {shown}")
        else:
            try:
                write_atomic(f, new)
            except OSError as e:
                _err(f"mgfe-fmt: error: {shown}: cannot write: {e.strerror}")
                worst = max(worst, ERROR)
                continue
            if not args.quiet:
                _err(f"reformatted {shown}")
    if not args.quiet and (files or skipped):
        verb = "would be reformatted" if args.check or args.diff else "reformatted"
        note = f", {skipped} file(s) skipped" if skipped else ""
        _err(f"{changed} file(s) {verb}, {unchanged} file(s) unchanged{note}")
    return worst


if __name__ == "__main__":
    sys.exit(main())
