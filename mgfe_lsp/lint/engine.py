"""Lint one include-connected component: check it, filter by configuration, apply suppressions.

This is the whole rule pipeline of the linter, and it implements no rule of its own except the
suppression ones: the checker (`check_files`) and, when available, the geometry checks do the
work. The result is plain data (`Finding`s with positions already resolved and the source lines
of their code frames), so it can cross process boundaries and be cached as JSON.

The checker, the parser, the geometry and the rule catalogue are imported inside the functions
that run on a cache miss: a warm run only reads the cache, and importing them (numpy, lark's
grammar, manifold3d) would cost more than the whole warm lint.
"""

from __future__ import annotations

import bisect
import hashlib
import os
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from functools import cache
from typing import TYPE_CHECKING, Any

from mgfe_lsp.diagnostics import Diagnostic, Severity
from mgfe_lsp.lint.config import Resolver, Settings
from mgfe_lsp.util import gc_paused, looks_binary, to_bytes
from mgfe_lsp.workspace import files
from mgfe_lsp.workspace.includes import is_absolute, resolve

if TYPE_CHECKING:
    from types import ModuleType

    from mgfe_lsp.semantics.checker import CheckResult
    from mgfe_lsp.syntax.tree import ParseResult
    from mgfe_lsp.workspace.loader import Loader

#: Source lines kept per finding for its code frame (longer ranges are elided).
FRAME_LINES = 4
#: Line terminators as the parser counts them (CRLF is one).
_EOL = re.compile(r"\r\n|\r|\n")


_UNSET: Any = object()
#: The geometry package, imported on the first cache miss (None: absent or incomplete).
_geometry: Any = _UNSET


def _geometry_module() -> ModuleType | None:
    global _geometry
    if _geometry is _UNSET:
        module: ModuleType | None
        try:  # geometry has heavy dependencies and may be absent or incomplete
            from mgfe_lsp import geometry as module
        except ImportError:  # pragma: no cover - depends on the installation
            module = None
        _geometry = module if hasattr(module, "check_primitives") else None
    found: ModuleType | None = _geometry
    return found


def geometry_available() -> bool:
    return _geometry_module() is not None


@dataclass(slots=True)
class Location:
    path: str
    line: int  # 0-based
    col: int  # 0-based, code points
    end_line: int
    end_col: int
    message: str = ""


@dataclass(slots=True)
class FindingFix:
    title: str
    safe: bool
    #: (start, end, new_text) offsets into the file's decoded text, plus their positions.
    edits: list[tuple[int, int, str]]
    positions: list[tuple[int, int, int, int]]


@dataclass(slots=True)
class Finding:
    path: str
    start: int
    end: int
    line: int
    col: int
    end_line: int
    end_col: int
    code: str
    name: str
    severity: int
    message: str
    # Tuples, so that the empty ones (nearly all) are one shared object, not a list each.
    related: Sequence[Location] = ()
    #: Include chain, outermost first: (includer, 0-based line of its `i` entity).
    chain: Sequence[tuple[str, int]] = ()
    fix: FindingFix | None = None
    #: The physical lines the range covers (at most FRAME_LINES), without terminators.
    source: list[str] = field(default_factory=list)

    @property
    def level(self) -> Severity:
        return Severity(self.severity)

    def sort_key(self) -> tuple[str, int, int, str, str]:
        return (self.path, self.start, self.end, self.code, self.message)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Finding:
        d = dict(d)
        d["related"] = tuple(Location(**r) for r in d["related"])
        d["chain"] = tuple(tuple(c) for c in d["chain"])
        if d["fix"] is not None:
            fx = d["fix"]
            d["fix"] = FindingFix(fx["title"], fx["safe"], [tuple(e) for e in fx["edits"]],
                                  [tuple(p) for p in fx["positions"]])  # fmt: skip
        return cls(**d)


@dataclass
class ComponentResult:
    findings: list[Finding]
    #: Every file the check read or looked for: path -> content hash ("" missing, "dir").
    deps: dict[str, str]
    #: The scene files that were checked (roots and fragments).
    files: list[str]


def check_files(inputs: list[str], **kw: Any) -> CheckResult:
    """The checker's `check_files`, imported on the first cache miss."""
    from mgfe_lsp.semantics.checker import check_files as check

    return check(inputs, **kw)


@cache
def _lint_loader_class() -> Any:  # a Loader subclass, defined on first use (lazy imports)
    """LintLoader, defined on first use: its base class imports the parser."""
    from mgfe_lsp.syntax.parser import Parser
    from mgfe_lsp.workspace.loader import Loader

    class LintLoader(Loader):
        """A Loader that applies each file's configured dialect and records every file it
        touches (scenes, includes, IES and grid files), so the cache can tell when a result is
        stale."""

        def __init__(
            self,
            overlays: dict[str, str],
            dialect_of: Callable[[str], str | None],
            scope_for: Callable[[str], files.Scope] | None = None,
        ):
            # A lint parses each file once: the parser keeps no per-line cache (memory).
            super().__init__(overlays=dict(overlays), scope_for=scope_for or files.Scopes(),
                             parser=Parser(line_cache=False))  # fmt: skip
            self.dialect_of = dialect_of
            self.touched: set[str] = set()
            #: Files the scene names that were refused (outside, devices): their stamp is
            #: the resolved path, never their content, which is never read.
            self.refused_deps: dict[str, str] = {}
            #: The files named as inputs: a binary one is refused instead of parsed.
            self.named: set[str] = set()

        def refusal(
            self, path: str, scope: files.Scope | None, word: str | None = None
        ) -> files.Refusal | None:
            why = super().refusal(path, scope, word)
            if why is None or why.kind in (files.MISSING, files.DIRECTORY):
                self.touched.add(path)
            else:
                self.refused_deps[path] = refused_stamp(path)
            return why

        def exists(self, path: str) -> bool:
            self.touched.add(path)
            return super().exists(path)

        def is_dir(self, path: str) -> bool:
            self.touched.add(path)
            return super().is_dir(path)

        def read_text(self, path: str) -> str | None:
            self.touched.add(path)
            return super().read_text(path)

        def parse(self, path: str) -> ParseResult | None:
            self.touched.add(path)
            if path in self.named and path not in self.overlays and _binary(path):
                # Named on the command line, so reported (MG411), never parsed: its bytes
                # would only make nonsense findings that quote them.
                self.refused[path] = files.Refusal(files.UNREADABLE, files.NOT_TEXT)
                return None
            self.dialect = self.dialect_of(path)
            return super().parse(path)

    return LintLoader


def _binary(path: str) -> bool:
    head = files.read_head(path, 8192)
    return head is not None and looks_binary(head)


def refused_stamp(path: str) -> str:
    """What a refused file's finding depends on: where the path leads, and what kind of thing
    is there (found without reading it)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        mode = 0
    return f"refused:{os.path.realpath(path)}:{mode:o}"


def content_hash(path: str, overlays: dict[str, str]) -> str:
    """Hash of what a file holds now ("" when missing, "dir" for a directory)."""
    if path in overlays:
        data = to_bytes(overlays[path])
    else:
        # Regular files only, size-capped before hashing: a device or FIFO is never opened.
        read = files.read_bytes(path)
        if isinstance(read, files.Refusal):
            return {files.MISSING: "", files.DIRECTORY: "dir"}.get(read.kind, read.kind)
        data = read
    return hashlib.blake2b(data, digest_size=16).hexdigest()


class _Positions:
    """Offset -> (line, col) for any file the findings mention, parsed or not."""

    def __init__(self, result: CheckResult, loader: Loader) -> None:
        self.result = result
        self.loader = loader
        self._starts: dict[str, tuple[str, list[int]]] = {}

    def _text(self, path: str) -> tuple[str, list[int]]:
        hit = self._starts.get(path)
        if hit is None:
            parse = self.result.parses.get(path)
            if parse is not None:
                hit = (parse.text, parse.line_starts)
            elif path in self.loader.refused:
                hit = ("", [0])  # refused, so never read: no frame can quote it
            else:
                text = self.loader.read_text(path) or ""
                hit = (text, [0, *(m.end() for m in _EOL.finditer(text))])
            self._starts[path] = hit
        return hit

    def at(self, path: str, offset: int) -> tuple[int, int]:
        _, starts = self._text(path)
        line = max(bisect.bisect_right(starts, offset) - 1, 0)
        return line, offset - starts[line]

    def lines(self, path: str, first: int, last: int) -> list[str]:
        text, starts = self._text(path)
        out = []
        for ln in range(first, min(last, first + FRAME_LINES - 1, len(starts) - 1) + 1):
            end = starts[ln + 1] if ln + 1 < len(starts) else len(text)
            out.append(text[starts[ln] : end].rstrip("\r\n"))
        return out


def _include_chains(result: CheckResult) -> dict[str, tuple[tuple[str, int], ...]]:
    """The first include chain that reaches each file (geometry findings carry none)."""
    chains: dict[str, tuple[tuple[str, int], ...]] = {r: () for r in result.roots}
    queue = list(result.roots)
    while queue:
        path = queue.pop(0)
        parse = result.parses.get(path)
        if parse is None:
            continue
        for node in parse.entities():
            if node.words[0] != "i" or len(node.words) < 2 or is_absolute(node.words[1]):
                continue
            target = resolve(path, node.words[1])
            if target not in chains and target in result.parses:
                chains[target] = chains[path] + ((path, node.start),)
                queue.append(target)
    return chains


def with_include_chains(found: Iterable[Diagnostic], result: CheckResult) -> list[Diagnostic]:
    """Geometry findings of `result`'s component, each given the first include chain that
    reaches its file (geometry reports none), as mgfe-lint and the server show them."""
    chains = None  # walking every entity for the chains only pays when a finding needs it
    out = []
    for d in found:
        if not d.chain:
            if chains is None:
                chains = _include_chains(result)
            if chains.get(d.path):
                d.chain = chains[d.path]
        out.append(d)
    return out


def lint_component(
    inputs: list[str],
    overlays: dict[str, str],
    resolver: Resolver,
    *,
    geometry: bool = True,
) -> ComponentResult:
    """Check `inputs` together (one `check_files` call) and turn the result into findings."""
    # The parses, the check and the findings are acyclic (the checker drops its one cycle) and
    # die with the component: between the phases that pause it themselves, the cyclic
    # collector would only walk them again (about 7% of a large scene's lint).
    with gc_paused():
        return _lint_component(inputs, overlays, resolver, geometry)


def _lint_component(
    inputs: list[str], overlays: dict[str, str], resolver: Resolver, geometry: bool
) -> ComponentResult:
    loader = _lint_loader_class()(
        overlays,
        lambda p: resolver.for_file(p).dialect(),
        files.Scopes(settings=resolver.scope_settings),
    )
    loader.named = set(inputs)
    # The findings need no table of definitions (a copy of every name the scene defines).
    result = check_files(inputs, loader=loader, definitions=False)
    raw: list[Diagnostic] = list(result.diagnostics)
    geo_module = _geometry_module() if geometry else None
    run_geometry = geo_module is not None
    if run_geometry and result.primitives:
        assert geo_module is not None
        raw += with_include_chains(geo_module.check_primitives(result.primitives), result)
    kept = apply_settings(raw, result.parses, resolver, geometry_ran=run_geometry)

    pos = _Positions(result, loader)
    findings = [_finding(d, sev, pos) for d, sev in kept]
    findings.sort(key=Finding.sort_key)
    deps = {p: content_hash(p, overlays) for p in sorted(loader.touched | set(result.parses))}
    deps.update(loader.refused_deps)
    return ComponentResult(findings, deps, sorted(result.parses))


def apply_settings(
    diagnostics: Iterable[Diagnostic],
    parses: dict[str, ParseResult],
    resolver: Resolver,
    *,
    geometry_ran: bool,
) -> list[tuple[Diagnostic, Severity]]:
    """The diagnostics the linter reports, with their configured severity.

    Applies each file's `select`/`ignore`/`severity` settings and its `# mgfe: ignore[...]`
    suppressions, and adds the suppression problems (malformed, unknown, unused). Shared by the
    CLI (`lint_component`) and the language server, so both report exactly the same.
    """
    from mgfe_lsp.lint import suppress

    codes: list[str] = []
    geo: frozenset[str] = frozenset()

    def active(settings: Settings) -> Callable[[str], bool]:
        def is_active(sel: str) -> bool:
            nonlocal codes, geo
            if not codes:  # the catalogue is only needed when a suppression went unused
                from mgfe_lsp.lint.catalogue import geometry_codes, load_rules

                codes, geo = sorted(load_rules()), geometry_codes()
            return any(
                c.startswith(sel) and settings.enabled(c) and (geometry_ran or c not in geo)
                for c in codes
            )

        return is_active

    sups = {path: suppress.scan(parse, path) for path, parse in parses.items()}
    kept: list[tuple[Diagnostic, Severity]] = []

    def consider(d: Diagnostic, settings: Settings) -> None:
        if not settings.enabled(d.code):
            return
        fs = sups.get(d.path)
        if fs is not None and fs.items and fs.silences(d):
            return
        kept.append((d, settings.severity_for(d.code, d.effective_severity)))

    for d in diagnostics:
        consider(d, resolver.for_file(d.path))
    for path, fs in sups.items():
        if not fs.items and not fs.problems:
            continue
        settings = resolver.for_file(path)
        for d in [*fs.problems, *suppress.unused(fs, active(settings))]:
            consider(d, settings)
    return kept


def _finding(d: Diagnostic, severity: Severity, pos: _Positions) -> Finding:
    line, col = pos.at(d.path, d.start)
    end_line, end_col = pos.at(d.path, max(d.end, d.start))
    related = []
    for r in d.related:
        rl, rc = pos.at(r.path, r.start)
        el, ec = pos.at(r.path, r.end)
        related.append(Location(r.path, rl, rc, el, ec, r.message))
    chain = tuple((p, pos.at(p, off)[0]) for p, off in d.chain)
    fix = None
    if d.fix is not None:
        edits = [(e.start, e.end, e.new_text) for e in d.fix.edits]
        positions = [(*pos.at(d.path, e.start), *pos.at(d.path, e.end)) for e in d.fix.edits]
        fix = FindingFix(d.fix.title, d.fix.safe, edits, positions)
    return Finding(
        d.path, d.start, d.end, line, col, end_line, end_col, d.code, d.rule.name,
        int(severity), d.message, tuple(related), chain, fix, pos.lines(d.path, line, end_line),
    )  # fmt: skip
