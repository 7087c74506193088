"""Collect the inputs, split them into include-connected components, lint them (in parallel and
through the cache) and merge the results in a deterministic order.

Components are found from a cheap scan of `i` lines that may over-approximate (a commented
`i` line joins two components, which only costs parallelism) but never misses an include, so
a fragment is always checked in its includers' context, whatever the job count.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from mgfe_lsp.lint.config import Overrides, Resolver
from mgfe_lsp.lint.engine import (
    ComponentResult,
    Finding,
    content_hash,
    lint_component,
    refused_stamp,
)
from mgfe_lsp.util import package_version
from mgfe_lsp.workspace import files as safe_files
from mgfe_lsp.workspace.collect import Inputs
from mgfe_lsp.workspace.includes import components

SUFFIXES = (".mgf", ".mgfe")


def code_fingerprint() -> str:
    """Version plus the size and mtime of every module and grammar file of the package, so a
    development checkout never reuses results computed by different code."""
    import hashlib

    pkg = Path(__file__).resolve().parents[1]
    h = hashlib.blake2b(package_version().encode(), digest_size=12)
    for p in sorted((*pkg.rglob("*.py"), *pkg.rglob("*.lark"), *pkg.parent.glob("grammar/*"))):
        try:
            st = p.stat()
        except OSError:
            continue
        h.update(f"{p.relative_to(pkg.parent).as_posix()}:{st.st_size}:{st.st_mtime_ns};".encode())
    return h.hexdigest()


# ------------------------------------------------------------------ cache
class Cache:
    """One JSON file per component, keyed on the inputs' content; valid while every file the
    check touched (includes, IES and grid files too) and its settings are unchanged."""

    def __init__(self, directory: str, salt: str) -> None:
        self.dir = Path(directory) / package_version()
        self.salt = f"{salt};{code_fingerprint()}"

    def key(self, inputs: list[str], overlays: dict[str, str]) -> str:
        import hashlib

        h = hashlib.blake2b(digest_size=16)
        h.update(self.salt.encode())
        for f in inputs:
            h.update(f"\0{f}\0{content_hash(f, overlays)}".encode())
        return h.hexdigest()

    def get(
        self, key: str, overlays: dict[str, str], fingerprint: Callable[[str], str]
    ) -> ComponentResult | None:
        try:
            data = json.loads((self.dir / f"{key}.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        try:
            for path, h in data["deps"].items():
                now = refused_stamp(path) if h.startswith("refused:") else None
                if (now or content_hash(path, overlays)) != h:
                    return None
            for path, fp in data["settings"].items():
                if fingerprint(path) != fp:
                    return None
            findings = [Finding.from_dict(f) for f in data["findings"]]
        except (KeyError, TypeError, ValueError):
            return None
        return ComponentResult(findings, data["deps"], data["files"])

    def put(self, key: str, result: ComponentResult, fingerprint: Callable[[str], str]) -> None:
        data = {
            "deps": result.deps,
            "settings": {p: fingerprint(p) for p in result.files},
            "files": result.files,
            "findings": [f.to_dict() for f in result.findings],
        }
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
            ignore = self.dir.parent / ".gitignore"
            if not ignore.exists():
                ignore.write_text("# created by mgfe-lint\n*\n", encoding="utf-8")
            import tempfile

            fd, tmp = tempfile.mkstemp(dir=self.dir, suffix=".tmp")
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                json.dump(data, f, separators=(",", ":"))
            os.replace(tmp, self.dir / f"{key}.json")
        except OSError:
            pass  # a read-only tree still lints, just without the cache


# ------------------------------------------------------------------ running
@dataclass
class RunOptions:
    geometry: bool = True
    jobs: int = 1
    cache_dir: str | None = None
    progress: bool = False


@dataclass
class RunResult:
    findings: list[Finding]
    files: list[str]  # every scene file checked (inputs and files reached through includes)
    cached: int = 0


def _work(
    batch: list[list[str]],
    overlays: dict[str, str],
    params: tuple[str | None, bool, Overrides],
    geometry: bool,
) -> list[ComponentResult]:
    resolver = Resolver(*params)
    return [lint_component(c, overlays, resolver, geometry=geometry) for c in batch]


def _batches(comps: list[list[str]], n: int) -> list[list[list[str]]]:
    """Whole components spread over n workers, largest first (by bytes) to balance them."""

    def size(c: list[str]) -> int:
        return sum(os.path.getsize(f) if os.path.isfile(f) else 0 for f in c)

    bins: list[tuple[int, list[list[str]]]] = [(0, []) for _ in range(n)]
    for c in sorted(comps, key=size, reverse=True):
        i = min(range(n), key=lambda k: bins[k][0])
        bins[i] = (bins[i][0] + size(c), bins[i][1] + [c])
    return [b for _, b in bins if b]


def run(inputs: Inputs, resolver: Resolver, opts: RunOptions) -> RunResult:
    comps = components(
        inputs.files, inputs.overlays, safe_files.Scopes(settings=resolver.scope_settings)
    )
    results: dict[int, ComponentResult] = {}
    cache = None
    fp = lambda p: resolver.for_file(p).fingerprint()  # noqa: E731
    keys: dict[int, str] = {}
    if opts.cache_dir is not None:
        cache = Cache(opts.cache_dir, f"geometry={opts.geometry}")
        for i, c in enumerate(comps):
            keys[i] = cache.key(c, inputs.overlays)
            hit = cache.get(keys[i], inputs.overlays, fp)
            if hit is not None:
                results[i] = hit
    cached = len(results)
    todo = [i for i in range(len(comps)) if i not in results]
    progress = _Progress(len(todo)) if opts.progress and todo else None
    if opts.jobs > 1 and len(todo) > 1:
        from concurrent.futures import ProcessPoolExecutor

        index = {tuple(comps[i]): i for i in todo}
        batches = _batches([comps[i] for i in todo], opts.jobs)
        with ProcessPoolExecutor(max_workers=len(batches)) as pool:
            futures = [pool.submit(_work, b, inputs.overlays, resolver.params(), opts.geometry)
                       for b in batches]  # fmt: skip
            for b, fut in zip(batches, futures, strict=True):
                for c, res in zip(b, fut.result(), strict=True):
                    results[index[tuple(c)]] = res
                    if progress:
                        progress.step()
    else:
        for i in todo:
            results[i] = lint_component(comps[i], inputs.overlays, resolver,
                                        geometry=opts.geometry)  # fmt: skip
            if progress:
                progress.step()
    if progress:
        progress.done()
    if cache is not None:
        for i in todo:
            cache.put(keys[i], results[i], fp)
    findings: dict[tuple[str, int, int, str, str], Finding] = {}
    files: set[str] = set()
    for res in results.values():
        files.update(res.files)
        for f in res.findings:
            findings.setdefault(f.sort_key(), f)
    # Sorting the items reuses the keys built above (keys are unique: no Finding is compared).
    ordered = [f for _, f in sorted(findings.items(), key=lambda kv: kv[0])]
    return RunResult(ordered, sorted(files), cached)


class _Progress:
    """A one-line bar on stderr (only used when stderr is a terminal and not in CI)."""

    def __init__(self, total: int) -> None:
        self.total, self.n = total, 0

    def step(self) -> None:
        self.n += 1
        width = 30
        filled = width * self.n // self.total
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.n}/{self.total}")
        sys.stderr.flush()

    def done(self) -> None:
        sys.stderr.write("\r" + " " * 50 + "\r")
        sys.stderr.flush()
