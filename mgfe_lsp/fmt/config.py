"""Formatter configuration files: `mgfe.toml` (`[format]`) or `pyproject.toml`
(`[tool.mgfe.format]`), the closest one to each formatted file winning."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import Any

import mgfe_lsp.lint.config as lint_config
from mgfe_lsp.fmt.options import FormatOptions
from mgfe_lsp.workspace.config import ConfigError, Finder

__all__ = ["ConfigCache", "ConfigError", "find_config", "options_with", "settings"]

#: Keys a configuration may set, shared with mgfe-lint's check of the same table.
KEYS = lint_config.FORMAT_KEYS


def _table(path: Path, finder: Finder | None = None) -> dict[str, Any] | None:
    """The format table of a config file; None when a pyproject.toml does not configure mgfe."""
    mgfe = (finder or Finder()).table(path)
    if mgfe is None:
        return None
    table = mgfe.get("format", {})
    if not isinstance(table, dict):
        raise ConfigError(f"{path}: the format settings must be a table")
    return table


def settings(path: Path, finder: Finder | None = None) -> dict[str, Any]:
    """Validated settings of one config file (keys as in `FormatOptions`)."""
    return validate(_table(path, finder) or {}, path)


def validate(table: dict[str, Any], path: Path | str) -> dict[str, Any]:
    """The format table's settings, checked; unknown keys as mgfe-lint refuses them."""
    lint_config.check_format_keys(table, Path(path).as_posix())
    out = {key.replace("-", "_"): value for key, value in table.items()}
    try:
        FormatOptions(**out)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{path}: {e}") from e
    if "normalize_numbers" in out and not isinstance(out["normalize_numbers"], bool):
        raise ConfigError(f"{path}: normalize_numbers must be true or false")
    return out


def find_config(start: Path) -> Path | None:
    """The closest `mgfe.toml`, or `pyproject.toml` with a `[tool.mgfe]` table, at or above
    `start` (a directory). In one directory `mgfe.toml` wins."""
    return Finder().find(start)


class ConfigCache:
    """Per-directory lookups, so formatting a tree reads each config file once."""

    def __init__(self, explicit: Path | None = None) -> None:
        self.explicit = explicit
        self._finder = Finder()
        self._settings: dict[Path, dict[str, Any]] = {}

    def for_file(self, file: Path) -> tuple[Path | None, dict[str, Any]]:
        if self.explicit is not None:
            cfg: Path | None = self.explicit
        else:
            cfg = self._finder.find(file.resolve().parent)
        if cfg is None:
            return None, {}
        if cfg not in self._settings:
            self._settings[cfg] = settings(cfg, self._finder)
        return cfg, self._settings[cfg]


def options_with(base: dict[str, Any], overrides: dict[str, Any]) -> FormatOptions:
    merged = {**base, **{k: v for k, v in overrides.items() if v is not None}}
    known = {f.name for f in fields(FormatOptions)}
    return FormatOptions(**{k: v for k, v in merged.items() if k in known})
