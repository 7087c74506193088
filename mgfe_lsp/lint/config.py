"""Linter configuration: `mgfe.toml` (top-level keys) or `[tool.mgfe]` in `pyproject.toml`.

The closest configuration file to each linted file wins (in one directory `mgfe.toml` beats
`pyproject.toml`, and a `pyproject.toml` without `[tool.mgfe]` is skipped). A configuration that
cannot be read or holds an unknown key, code or level raises `ConfigError` (exit 2): a silent
fallback to the defaults would make CI lie. The formatter's `[format]` sub-table is its own.
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import os
from dataclasses import dataclass, field, replace
from pathlib import Path, PurePosixPath
from typing import Any

from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.lint.catalogue import load_rules
from mgfe_lsp.util import norm
from mgfe_lsp.workspace import files
from mgfe_lsp.workspace.config import CONFIG_NAMES, ConfigError, Finder, load_table

__all__ = ["CONFIG_NAMES", "ConfigError", "Resolver", "Settings"]
LEVELS = ("error", "warning", "info", "hint")
DIALECTS = ("mgf", "mgfe")
#: Directory names never entered while collecting files (explicitly named files still count).
DEFAULT_EXCLUDE = (
    ".git", ".hg", ".svn", ".bzr", "node_modules", ".mgfe_cache", "__pycache__", ".venv",
    "venv", ".tox", ".nox", ".mypy_cache", ".pytest_cache", ".ruff_cache", "build", "dist",
    "site-packages",
)  # fmt: skip
DEFAULT_INCLUDE = ("*.mgf", "*.mgfe")
KEYS = (
    "select", "extend-select", "ignore", "per-file-ignores", "severity", "dialect", "include",
    "exclude", "extend-exclude", "fail-on", "show-severity", "format", "workspace-root",
    "allow-outside-workspace",
)  # fmt: skip
#: Keys of the `[format]` table (`force` is a command-line decision, never a file's).
FORMAT_KEYS = ("indent", "width", "max_blank_lines", "normalize_numbers")


def known_codes() -> list[str]:
    """Codes a selector may name: every rule's and the retired ones (which select nothing)."""
    from mgfe_lsp.rules import RETIRED

    # Imports every rule-declaring module, so only called when a selector must be validated.
    return sorted([*load_rules(), *RETIRED])


def check_selector(sel: str, where: str) -> str:
    """A code or a prefix of at least one code (`MG3`, `MG201`); `ALL` selects everything."""
    if not isinstance(sel, str):
        raise ConfigError(f"{where}: rule selectors must be strings, not {sel!r}")
    s = sel.strip().upper()
    if s == "ALL":
        return "MG"
    if not s or not any(c.startswith(s) for c in known_codes()):
        raise ConfigError(f"{where}: unknown rule code or prefix `{sel}`")
    return s


def _selectors(value: Any, where: str) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list):
        raise ConfigError(f"{where}: expected a list of rule codes")
    return tuple(check_selector(v, where) for v in value)


def _globs(value: Any, where: str) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ConfigError(f"{where}: expected a list of glob patterns")
    return tuple(value)


def _level(value: Any, where: str) -> str:
    if not isinstance(value, str) or value.strip().lower() not in LEVELS:
        raise ConfigError(f"{where}: `{value}` is not a level ({', '.join(LEVELS)})")
    return value.strip().lower()


def glob_match(pattern: str, rel: str) -> bool:
    """Match a config glob against a path relative to the config's directory.

    Patterns without `/` match the file name anywhere (like `.gitignore`); `**/` matches any
    number of directories, including none.
    """
    if "/" not in pattern.rstrip("/"):
        return fnmatch.fnmatchcase(PurePosixPath(rel).name, pattern) or fnmatch.fnmatchcase(
            rel, pattern
        )
    pat = pattern.lstrip("/")
    if fnmatch.fnmatchcase(rel, pat):
        return True
    while pat.startswith("**/"):
        pat = pat[3:]
        if fnmatch.fnmatchcase(rel, pat):
            return True
    # A directory pattern (`scenes/old` or `scenes/old/`) covers everything below it.
    return fnmatch.fnmatchcase(rel, pattern.strip("/") + "/*")


@dataclass(frozen=True)
class FileSettings:
    """What one configuration file says (validated), with the directory its globs start from."""

    source: str | None = None
    root: str = ""
    select: tuple[str, ...] = ("MG",)
    extend_select: tuple[str, ...] = ()
    ignore: tuple[str, ...] = ()
    per_file_ignores: tuple[tuple[str, tuple[str, ...]], ...] = ()
    severity: tuple[tuple[str, str], ...] = ()
    dialect: tuple[tuple[str, str], ...] = ()
    include: tuple[str, ...] = DEFAULT_INCLUDE
    exclude: tuple[str, ...] = ()
    fail_on: str = "error"
    #: lowest severity the terminal report shows (JSON and SARIF show everything)
    show_severity: str = "warning"
    #: Where scenes may name files from (absolute; None: discovered) and whether beyond it.
    workspace_root: str | None = None
    allow_outside_workspace: bool = False
    #: The user's own file (`--config`), not one the scanned tree carries: only such a file
    #: may widen where scenes read from (see `Resolver.scope_settings`).
    trusted: bool = False


def parse_table(table: dict[str, Any], source: str, root: str) -> FileSettings:
    kw: dict[str, Any] = {}
    for raw_key, value in table.items():
        key = raw_key.replace("_", "-")
        where = f"{source}: `{raw_key}`"
        if key not in KEYS:
            raise ConfigError(f"{source}: unknown key `{raw_key}` (known: {', '.join(KEYS)})")
        if key == "format":
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: the formatter settings must be a table")
            check_format_keys(value, source)
            continue
        if key in ("select", "extend-select", "ignore"):
            kw[key.replace("-", "_")] = _selectors(value, where)
        elif key == "per-file-ignores":
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: expected a table of glob = [codes]")
            kw["per_file_ignores"] = tuple(
                (g, _selectors(v, f"{where} {g!r}")) for g, v in value.items()
            )
        elif key == "severity":
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: expected a table of CODE = level")
            kw["severity"] = tuple(
                (check_selector(c, where), _level(v, f"{where} {c}")) for c, v in value.items()
            )
        elif key == "dialect":
            if not isinstance(value, dict):
                raise ConfigError(f'{where}: expected a table of glob = "mgf" | "mgfe"')
            for g, v in value.items():
                if v not in DIALECTS:
                    raise ConfigError(f"{where} {g!r}: `{v}` is not a dialect (mgf, mgfe)")
            kw["dialect"] = tuple(value.items())
        elif key == "include":
            kw["include"] = _globs(value, where)
        elif key in ("exclude", "extend-exclude"):
            kw["exclude"] = kw.get("exclude", ()) + _globs(value, where)
        elif key == "fail-on":
            kw["fail_on"] = _level(value, where)
        elif key == "show-severity":
            kw["show_severity"] = _level(value, where)
        elif key == "workspace-root":
            if not isinstance(value, str):
                raise ConfigError(f"{where}: expected a folder (relative to this file)")
            kw["workspace_root"] = Path(os.path.join(root, value)).as_posix()
        elif key == "allow-outside-workspace":
            if not isinstance(value, bool):
                raise ConfigError(f"{where}: expected true or false")
            kw["allow_outside_workspace"] = value
    return FileSettings(source=source, root=root, **kw)


def check_format_keys(table: dict[str, Any], source: str) -> None:
    """Refuse an unknown key in the `[format]` table (mgfe-fmt checks the values itself and uses
    this check too, so that both tools refuse the same files with the same message)."""
    for key in table:
        if key.replace("-", "_") not in FORMAT_KEYS:
            raise ConfigError(
                f"{source}: unknown format setting `{key}` (known: {', '.join(FORMAT_KEYS)})"
            )


def read_config(path: Path, finder: Finder | None = None) -> FileSettings | None:
    """Settings of one configuration file; None for a pyproject.toml without `[tool.mgfe]`."""
    table = finder.table(path) if finder is not None else load_table(path)
    if table is None:
        return None
    return parse_table(table, path.as_posix(), path.parent.resolve().as_posix())


@dataclass(frozen=True)
class Overrides:
    """Command-line settings: they apply on top of every file's configuration."""

    select: tuple[str, ...] | None = None
    extend_select: tuple[str, ...] = ()
    ignore: tuple[str, ...] = ()
    exclude: tuple[str, ...] = ()
    include: tuple[str, ...] | None = None
    fail_on: str | None = None
    show_severity: str | None = None
    workspace_root: str | None = None
    allow_outside_workspace: bool = False


def _best(code: str, table: tuple[tuple[str, Any], ...]) -> Any:
    """The value of the longest selector matching `code` (None when none does)."""
    best, best_len = None, -1
    for sel, value in table:
        if code.startswith(sel) and len(sel) > best_len:
            best, best_len = value, len(sel)
    return best


@dataclass(frozen=True)
class Settings:
    """The resolved settings for one file: its configuration plus the command line."""

    file: FileSettings
    cli: Overrides
    rel: str  # the file's path relative to the configuration's directory
    ignored_here: tuple[str, ...] = field(default=())
    #: code -> enabled, memoised: a scene can have thousands of findings of a few codes.
    _enabled: dict[str, bool] = field(default_factory=dict, compare=False, repr=False)

    def enabled(self, code: str) -> bool:
        hit = self._enabled.get(code)
        if hit is None:
            hit = self._enabled[code] = self._resolve_enabled(code)
        return hit

    def _resolve_enabled(self, code: str) -> bool:
        """The most specific selector wins (ruff's rule); on a tie `ignore` wins."""
        select = self.cli.select if self.cli.select is not None else self.file.select
        table = [(s, True) for s in (*select, *self.file.extend_select, *self.cli.extend_select)]
        table += [(s, False) for s in (*self.file.ignore, *self.cli.ignore, *self.ignored_here)]
        best, best_len = False, -1
        for sel, on in table:
            if code.startswith(sel) and (len(sel) > best_len or (len(sel) == best_len and not on)):
                best, best_len = on, len(sel)
        return best

    def severity_for(self, code: str, default: Severity) -> Severity:
        level = _best(code, self.file.severity)
        return Severity.parse(level) if level else default

    def dialect(self) -> str | None:
        for pattern, dialect in reversed(self.file.dialect):  # later entries are more specific
            if glob_match(pattern, self.rel):
                return dialect
        return None

    def as_dict(self) -> dict[str, Any]:
        f, c = self.file, self.cli
        return {
            "config": f.source,
            "select": list(c.select if c.select is not None else f.select),
            "extend-select": [*f.extend_select, *c.extend_select],
            "ignore": [*f.ignore, *c.ignore],
            "per-file-ignores": list(self.ignored_here),
            "severity": dict(f.severity),
            "dialect": self.dialect(),
            "include": list(c.include if c.include is not None else f.include),
            "exclude": [*f.exclude, *c.exclude],
            "fail-on": c.fail_on or f.fail_on,
            "show-severity": c.show_severity or f.show_severity,
            "workspace-root": c.workspace_root or f.workspace_root,
            "allow-outside-workspace": c.allow_outside_workspace
            or (f.trusted and f.allow_outside_workspace),
        }

    def fingerprint(self) -> str:
        blob = json.dumps(self.as_dict(), sort_keys=True).encode()
        return hashlib.blake2b(blob, digest_size=12).hexdigest()


def _relative(path: str, base: str) -> str:
    try:
        return PurePosixPath(path).relative_to(base).as_posix()
    except ValueError:
        return path


def _rel(path: str, root: str) -> str:
    try:
        return PurePosixPath(path).relative_to(root).as_posix()
    except ValueError:
        return PurePosixPath(path).name


class Resolver:
    """Finds and caches the configuration of each file (or the one given with `--config`)."""

    def __init__(
        self, explicit: str | None = None, isolated: bool = False, cli: Overrides | None = None
    ) -> None:
        self.explicit = explicit
        self.isolated = isolated
        self.cli = cli or Overrides()
        self._dirs: dict[str, FileSettings] = {}
        self._files: dict[str, FileSettings | None] = {}
        self._finder = Finder()
        self._settings: dict[str, Settings] = {}
        if explicit is not None:
            p = Path(explicit)
            if not p.is_file():
                raise ConfigError(f"{explicit}: no such configuration file")
            fs = self._read(p)
            if fs is None:  # an explicit pyproject.toml without [tool.mgfe]: plain defaults
                fs = FileSettings(source=p.as_posix(), root=p.parent.resolve().as_posix())
            self._explicit_settings = replace(fs, trusted=True)  # the user named it
        #: Settings a project's configuration tried and did not get (one message per file).
        self.warnings: dict[str, str] = {}
        self.warning_dirs: dict[str, str] = {}

    def params(self) -> tuple[str | None, bool, Overrides]:
        """What a worker process needs to build the same resolver."""
        return self.explicit, self.isolated, self.cli

    def _read(self, path: Path) -> FileSettings | None:
        key = path.as_posix()
        if key not in self._files:
            self._files[key] = read_config(path, self._finder)
        return self._files[key]

    def file_settings(self, directory: str) -> FileSettings:
        if self.isolated:
            return FileSettings(root=directory)
        if self.explicit is not None:
            return self._explicit_settings
        hit = self._dirs.get(directory)
        if hit is not None:
            return hit
        path = self._finder.find(Path(directory))
        found = self._read(path) if path is not None else None
        if found is None:
            found = FileSettings(root=directory)
        self._dirs[directory] = found
        return found

    def for_file(self, path: str) -> Settings:
        """Settings for an absolute posix path."""
        s = self._settings.get(path)
        if s is None:
            fs = self.file_settings(os.path.dirname(path))
            rel = _rel(path, fs.root)
            ignored = tuple(
                code for pattern, codes in fs.per_file_ignores if glob_match(pattern, rel)
                for code in codes
            )  # fmt: skip
            s = Settings(fs, self.cli, rel, ignored)
            self._settings[path] = s
        return s

    # The `workspace.collect.Selection` of mgfe-lint and mgfe-fmt.
    def prunes(self, directory: str) -> bool:
        return PurePosixPath(directory).name in DEFAULT_EXCLUDE or self._excluded(directory)

    def collects(self, path: str) -> bool:
        """Whether a file met in a directory is collected; names match whatever their case
        (DOS-era scenes are `SCENE.MGF`)."""
        settings = self.for_file(path)
        patterns = (
            settings.cli.include if settings.cli.include is not None else settings.file.include
        )
        rel = settings.rel.lower()
        return any(glob_match(p.lower(), rel) for p in patterns) and not self._excluded(path)

    def _excluded(self, path: str) -> bool:
        """Config excludes are relative to their file's directory, command-line ones to the cwd."""
        settings = self.for_file(path)
        if any(glob_match(p, settings.rel) for p in settings.file.exclude):
            return True
        cwd_rel = _relative(path, norm(os.getcwd()))
        return any(glob_match(p, cwd_rel) for p in settings.cli.exclude)

    def scope_settings(self, path: str) -> tuple[str | None, bool]:
        """The workspace root (None: discover it) and the outside opt-in for a top-level file.

        The scanned tree is untrusted, its configuration files included: a project's own
        `mgfe.toml` may narrow the root (a `workspace-root` at or below its folder) but not
        widen it, and cannot set `allow-outside-workspace`. Only the user can: the command
        line, `MGFE_ALLOW_OUTSIDE_WORKSPACE=1`, a file named with `--config`, or the editor's
        setting. What a project file tried is kept in `warnings`.
        """
        c = self.cli
        try:
            f = self.for_file(path).file
        except ConfigError:
            return c.workspace_root, c.allow_outside_workspace
        root = c.workspace_root
        if root is None and f.workspace_root is not None:
            if f.trusted or files.inside(f.workspace_root, f.root):
                root = f.workspace_root
            else:
                self._refuse(f, "`workspace-root` outside its own folder is ignored")
        allow = c.allow_outside_workspace
        if f.allow_outside_workspace and not allow:
            if f.trusted:
                allow = True
            else:
                self._refuse(f, "`allow-outside-workspace` is ignored")
        return root, allow

    def _refuse(self, f: FileSettings, what: str) -> None:
        key = f"{f.source}: {what}"
        # The folder the refused file configures: the server shows the warning on its scenes.
        self.warning_dirs.setdefault(key, os.path.dirname(f.source or ""))
        self.warnings.setdefault(
            key,
            f"{key}: a project's configuration cannot let its scenes read outside their "
            "workspace (the user can: --allow-outside-workspace, "
            "MGFE_ALLOW_OUTSIDE_WORKSPACE=1, --config FILE or the editor setting)",
        )

    def fail_on(self, cwd: str) -> Severity:
        level = self.cli.fail_on or self.file_settings(cwd).fail_on
        return Severity.parse(level)

    def show_severity(self, cwd: str) -> Severity:
        level = self.cli.show_severity or self.file_settings(cwd).show_severity
        return Severity.parse(level)
