"""Configuration discovery shared by mgfe-lint, mgfe-fmt and mgfe-lsp.

A configuration is `mgfe.toml` (top-level keys) or the `[tool.mgfe]` table of a
`pyproject.toml`. The closest one at or above a file's directory wins; in one directory
`mgfe.toml` beats `pyproject.toml`, and a `pyproject.toml` without `[tool.mgfe]` is skipped.
Each front end reads its own keys from the table (the linter the top level, the formatter the
`[format]` sub-table); a file that cannot be read or holds a bad value raises the one
`ConfigError`: a silent fallback to the defaults would make CI lie.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mgfe_lsp.workspace import files

#: The largest configuration file read (a real one is a few hundred bytes).
MAX_CONFIG_BYTES = 1024 * 1024
#: File names that hold a configuration, in the order one directory is searched.
CONFIG_NAMES = ("mgfe.toml", "pyproject.toml")


class ConfigError(Exception):
    """A configuration file or option that cannot be used."""


def is_config_name(name: str) -> bool:
    """A file whose change can change the configuration (an editor watches these)."""
    return name in CONFIG_NAMES


def load_table(path: Path) -> dict[str, Any] | None:
    """The mgfe table of one configuration file; None for a pyproject.toml without
    `[tool.mgfe]`."""
    import tomllib  # most runs find no configuration file: import the parser when one exists

    # The scanned tree holds these files: a regular file of sane size only, so a FIFO or a
    # `mgfe.toml` of gigabytes cannot hang or exhaust the run.
    raw = files.read_bytes(str(path), max_bytes=MAX_CONFIG_BYTES)
    if isinstance(raw, files.Refusal):
        raise ConfigError(f"{path}: cannot read the configuration: {raw.message}")
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise ConfigError(f"{path}: cannot read the configuration: {e}") from e
    if path.name != "pyproject.toml":
        return data
    tool = data.get("tool", {})
    if not isinstance(tool, dict) or "mgfe" not in tool:
        return None
    table = tool["mgfe"]
    if not isinstance(table, dict):
        raise ConfigError(f"{path}: [tool.mgfe] must be a table")
    return table


class Finder:
    """The configuration in force for each directory, each file read once."""

    def __init__(self) -> None:
        self._tables: dict[Path, dict[str, Any] | None] = {}
        self._dirs: dict[Path, Path | None] = {}

    def table(self, path: Path) -> dict[str, Any] | None:
        if path not in self._tables:
            self._tables[path] = load_table(path)
        return self._tables[path]

    def find(self, directory: Path) -> Path | None:
        """The closest configuration file at or above `directory`."""
        if directory in self._dirs:
            return self._dirs[directory]
        found: Path | None = None
        for d in (directory, *directory.parents):
            for name in CONFIG_NAMES:
                cand = d / name
                if cand.is_file() and self.table(cand) is not None:
                    found = cand
                    break
            if found is not None:
                break
        self._dirs[directory] = found
        return found
