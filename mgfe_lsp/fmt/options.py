"""Formatter options: one frozen dataclass shared by the API, the CLI and the language server."""

from __future__ import annotations

from dataclasses import dataclass

#: Columns a tab occupies when measuring line width (only with ``indent="tab"``).
TAB_COLUMNS = 8


@dataclass(frozen=True, slots=True)
class FormatOptions:
    #: Spaces per indentation level, or ``"tab"`` for one tab per level.
    indent: int | str = 2
    #: Target line width; longer entities are wrapped with backslash continuations.
    width: int = 100
    #: Longest run of blank lines kept between two non-blank lines.
    max_blank_lines: int = 1
    #: Rewrite numbers to a canonical spelling of the same value (`.5` -> `0.5`).
    normalize_numbers: bool = False
    #: Format a file with syntax errors, leaving every malformed line byte for byte.
    force: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.indent, bool) or not (
            self.indent == "tab" or (isinstance(self.indent, int) and 0 <= self.indent <= 16)
        ):
            raise ValueError(f"indent must be 0..16 spaces or 'tab', not {self.indent!r}")
        if isinstance(self.width, bool) or not isinstance(self.width, int) or self.width < 10:
            raise ValueError(f"width must be an integer >= 10, not {self.width!r}")
        mbl = self.max_blank_lines
        if isinstance(mbl, bool) or not isinstance(mbl, int) or mbl < 0:
            raise ValueError(f"max_blank_lines must be an integer >= 0, not {mbl!r}")

    @property
    def indent_unit(self) -> str:
        return "\t" if self.indent == "tab" else " " * int(self.indent)

    @property
    def indent_columns(self) -> int:
        return TAB_COLUMNS if self.indent == "tab" else int(self.indent)
