"""Benchmark: the language server over stdio, as an editor drives it (prints; asserts nothing).

    python tests/bench/bench_server.py [--edits 40] [--lines 59000] [--compare CHECKOUT]

For each scene a real `mgfe-lsp` process is started and driven over stdin/stdout:

* keystroke -> diagnostics: a one-character edit (a digit typed into, then deleted from, a
  coordinate somewhere in the file), timed from `didChange` to the `publishDiagnostics` of
  that version, p50 / p95, with a pause between keystrokes (an author typing, not a burst);
* hover, completion (after `f `) and definition sent right after a keystroke, p95;
* open -> first diagnostics, and the server's resident memory (VmRSS, VmHWM), for the big scene.

Scenes: a 5k-line synthetic scene, the real-shaped 59k-line office scene of
`realistic.real_shaped_scene`, and a fragment of a multi-file scene (a 600-line part opened in
its workspace, so it is checked in its includer's context). Beside each figure, measured in the
same run: a fresh full check of the same text (`check_files`, in this process) and Radiance's
`mgf2rad` re-reading the file (when installed).
Targets (issue 12): p50 <= 15 ms at 5k lines, <= 46 ms at 60k, <= 100 ms in a fragment;
hover/completion/definition p95 <= 20 ms; open -> first diagnostics <= 1 s; memory <= 300 MB.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path[:0] = [str(HERE), str(HERE.parent), str(REPO)]

from lsprotocol import types  # noqa: E402
from pygls.lsp.client import LanguageClient  # noqa: E402
from realistic import real_shaped_scene  # noqa: E402
from synth import synthetic_scene, timed  # noqa: E402

from mgfe_lsp.semantics.checker import check_files  # noqa: E402
from mgfe_lsp.workspace.loader import Loader, norm  # noqa: E402

try:
    from oracle import radiance_bin
except ImportError:  # pragma: no cover - the oracle helpers moved
    radiance_bin = None  # type: ignore[assignment]


@dataclass
class Scene:
    label: str
    path: Path
    target_ms: float
    workspace: Path | None = None
    files: dict[Path, str] = field(default_factory=dict)


def pct(xs: list[float], p: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, round(p / 100 * (len(xs) - 1)))]


def rss_mb(pid: int) -> tuple[float, float]:
    """(VmRSS, VmHWM) of a process in MB (Linux)."""
    got = {}
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            k, _, v = line.partition(":")
            if k in ("VmRSS", "VmHWM"):
                got[k] = int(v.split()[0]) / 1024
    except OSError:
        return float("nan"), float("nan")
    return got.get("VmRSS", float("nan")), got.get("VmHWM", float("nan"))


def cpu_s(pid: int) -> float:
    """User + system CPU seconds a process has used so far (Linux)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return float("nan")
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class Driver:
    """One server process and the notifications it sent, time-stamped on arrival."""

    def __init__(self, checkout: Path = REPO) -> None:
        self.checkout = checkout
        self.client = LanguageClient("bench", "1")
        self.published: dict[tuple[str, int | None], float] = {}
        self.arrived = asyncio.Event()

        @self.client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def _diags(params: types.PublishDiagnosticsParams) -> None:
            self.published.setdefault((params.uri, params.version), time.perf_counter())
            self.arrived.set()

    async def start(self, workspace: Path | None) -> None:
        env = {**os.environ, "PYTHONPATH": str(self.checkout)}
        await self.client.start_io(sys.executable, "-m", "mgfe_lsp.server.app", env=env,
                                   cwd=str(self.checkout))  # fmt: skip
        folders = [types.WorkspaceFolder(uri=workspace.as_uri(), name="ws")] if workspace else None
        caps = types.ClientCapabilities(
            text_document=types.TextDocumentClientCapabilities(
                hover=types.HoverClientCapabilities(),
                completion=types.CompletionClientCapabilities(),
            )
        )
        await self.client.initialize_async(
            types.InitializeParams(capabilities=caps, workspace_folders=folders)
        )
        self.client.initialized(types.InitializedParams())

    @property
    def pid(self) -> int:
        return self.client._server.pid  # type: ignore[union-attr]

    async def published_at(self, uri: str, version: int, timeout: float = 120) -> float:
        deadline = time.perf_counter() + timeout
        while (uri, version) not in self.published:
            self.arrived.clear()
            left = deadline - time.perf_counter()
            if left <= 0:
                raise TimeoutError(f"no diagnostics for version {version}")
            try:
                await asyncio.wait_for(self.arrived.wait(), left)
            except TimeoutError:
                pass
        return self.published[(uri, version)]

    async def stop(self) -> None:
        await self.client.shutdown_async(None)
        self.client.exit(None)
        await self.client.stop()


def edit_sites(text: str, n: int, seed: int = 3) -> list[int]:
    """Offsets just after `p ` on coordinate lines spread over the file."""
    rng = random.Random(seed)
    sites = []
    lines = text.splitlines(True)
    starts = [0]
    for ln in lines:
        starts.append(starts[-1] + len(ln))
    candidates = [k for k, ln in enumerate(lines) if ln.lstrip().startswith("p ")]
    for k in rng.sample(candidates, min(n, len(candidates))):
        sites.append(starts[k] + lines[k].index("p ") + 2)
    return sites


def position(text: str, offset: int) -> types.Position:
    line = text.count("\n", 0, offset)
    return types.Position(line=line, character=offset - (text.rfind("\n", 0, offset) + 1))


def ref_site(text: str) -> tuple[types.Position, types.Position]:
    """A vertex name on an `f` line (hover, definition) and the spot after `f ` (completion)."""
    k = text.index("\nf ", len(text) // 2) + 1
    return position(text, k + 3), position(text, k + 2)


async def keystrokes(d: Driver, uri: str, text: str, n: int, ask: bool, version: int = 1,
                     seed: int = 3) -> tuple[list[float], dict[str, list[float]], int]:  # fmt: skip
    """Latencies (ms) of one-character edits, and (`ask`) of requests sent right after one."""
    lat: list[float] = []
    asked: dict[str, list[float]] = {"hover": [], "completion": [], "definition": []}
    name_pos, after_f = ref_site(text)
    doc = types.TextDocumentIdentifier(uri=uri)
    for k, off in enumerate(edit_sites(text, n, seed)):
        pos = position(text, off)
        for insert in (True, False):
            version += 1
            if insert:
                rng = types.Range(start=pos, end=pos)
                new = "1"
            else:
                rng = types.Range(start=pos, end=types.Position(pos.line, pos.character + 1))
                new = ""
            t0 = time.perf_counter()
            d.client.text_document_did_change(
                types.DidChangeTextDocumentParams(
                    text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                    content_changes=[types.TextDocumentContentChangePartial(range=rng, text=new)],
                )
            )
            if ask and not insert:  # a request right after the keystroke, while it is checked
                which = ("hover", "completion", "definition")[k % 3]
                t1 = time.perf_counter()
                if which == "hover":
                    await d.client.text_document_hover_async(
                        types.HoverParams(text_document=doc, position=name_pos)
                    )
                elif which == "completion":
                    await d.client.text_document_completion_async(
                        types.CompletionParams(text_document=doc, position=after_f)
                    )
                else:
                    await d.client.text_document_definition_async(
                        types.DefinitionParams(text_document=doc, position=name_pos)
                    )
                asked[which].append((time.perf_counter() - t1) * 1000)
            lat.append((await d.published_at(uri, version) - t0) * 1000)
            await asyncio.sleep(0.12)  # typing pace: each keystroke finds the server idle
    return lat, asked, version


async def warm_client(d: Driver, uri: str, text: str) -> None:
    """One untimed request of each kind: the client's converter builds its code for a message
    type on first use (20 ms for a completion list), which is not the server's latency."""
    name_pos, after_f = ref_site(text)
    doc = types.TextDocumentIdentifier(uri=uri)
    await d.client.text_document_hover_async(
        types.HoverParams(text_document=doc, position=name_pos)
    )
    await d.client.text_document_completion_async(
        types.CompletionParams(text_document=doc, position=after_f)
    )
    await d.client.text_document_definition_async(
        types.DefinitionParams(text_document=doc, position=name_pos)
    )


def fresh_check_ms(scene: Scene) -> float:
    """A fresh full check of the same files, in this process (best of 3)."""
    overlays = {norm(p): t for p, t in scene.files.items()}
    paths = [norm(p) for p in scene.files] if scene.workspace else [norm(scene.path)]
    best = min(
        timed(lambda: check_files(paths, loader=Loader(overlays=dict(overlays)), collect=False))
        for _ in range(3)
    )
    return best * 1000


def mgf2rad_ms(path: Path) -> float | None:
    exe = radiance_bin("mgf2rad") if radiance_bin is not None else None
    if not exe:
        return None
    runs = []
    for _ in range(3):
        t = time.perf_counter()
        subprocess.run([exe, str(path)], cwd=path.parent, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, check=False)  # fmt: skip
        runs.append(time.perf_counter() - t)
    return statistics.median(runs) * 1000


async def bench(scene: Scene, edits: int, big: bool, checkout: Path = REPO) -> None:
    d = Driver(checkout)
    await d.start(scene.workspace)
    uri = scene.path.as_uri()
    text = scene.files[scene.path]
    t0 = time.perf_counter()
    d.client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(uri=uri, language_id="mgf", version=1, text=text)
        )
    )
    opened = (await d.published_at(uri, 1) - t0) * 1000
    await asyncio.sleep(0.5)  # let a background includer scan finish (the fragment's context)
    # Keystrokes alone first, then keystrokes each followed by a request (which may make the
    # server build a names index while it checks).
    lat, _, version = await keystrokes(d, uri, text, edits, ask=False)
    await warm_client(d, uri, text)
    _, asked, _ = await keystrokes(d, uri, text, edits, ask=True, version=version, seed=5)
    rss, hwm = rss_mb(d.pid)
    cpu = cpu_s(d.pid)
    await d.stop()
    full = fresh_check_ms(scene)
    rad = mgf2rad_ms(scene.path)
    p50, p95 = statistics.median(lat), pct(lat, 95)
    lines = text.count("\n")
    whose = "" if checkout == REPO else f", the server of {checkout}"
    print(f"\n{scene.label} ({lines} lines{whose}; load {os.getloadavg()[0]:.1f})")
    print(f"  keystroke -> diagnostics  p50 {p50:7.1f} ms  p95 {p95:7.1f} ms   "
          f"(target p50 <= {scene.target_ms:g} ms)")  # fmt: skip
    ref = f"  fresh full check         {full:7.1f} ms   keystroke p50 = {p50 / full:5.2f}x of it"
    print(ref)
    if rad is not None:
        print(f"  mgf2rad re-read          {rad:7.1f} ms   keystroke p50 = {p50 / rad:5.2f}x of it")
    else:
        print("  mgf2rad re-read          (mgf2rad not installed)")
    print(f"  server CPU for the session {cpu:6.2f} s ({4 * edits} keystrokes, "
          f"{edits} requests, the open)")  # fmt: skip
    for which, xs in asked.items():
        if xs:
            print(f"  {which:<11} after a keystroke  p50 {statistics.median(xs):6.1f} ms  "
                  f"p95 {pct(xs, 95):6.1f} ms   (target p95 <= 20 ms)")  # fmt: skip
    if big:
        print(f"  open -> first diagnostics {opened:7.1f} ms   (target <= 1000 ms; a fresh "
              f"check is {full:.0f} ms)")  # fmt: skip
        print(f"  server memory  RSS {rss:6.0f} MB  peak {hwm:6.0f} MB   (target <= 300 MB)")


def scenes(tmp: Path, lines: int) -> list[Scene]:
    out = []
    small = tmp / "small"
    small.mkdir()
    p = small / "synthetic5k.mgf"
    out.append(Scene("5k-line synthetic scene", p, 15, files={p: synthetic_scene(5_000)}))
    office = tmp / "office"
    office.mkdir()
    main, parts = real_shaped_scene(lines)
    p = office / "office.mgf"
    files = {p: main, **{office / name: t for name, t in parts.items()}}
    out.append(Scene(f"real-shaped {lines // 1000}k-line office scene", p, 46, files=files))
    # A multi-file scene: a main file that includes ten 600-line parts; a part is opened.
    multi = tmp / "hospital"
    (multi / "parts").mkdir(parents=True)
    head = ["# hospital: shared materials and vertices", "m wall =", "\tc", "\trd .6"]
    body = synthetic_scene(600, seed=11).splitlines()
    files = {}
    for k in range(10):
        part = multi / "parts" / f"wing{k}.mgf"
        files[part] = (
            "m wall\n"
            + "\n".join(body[5:])
            .replace("v", f"w{k}v")
            .replace("\tp", "\tp")
            .replace(f"w{k}v ", "v ")
            + "\n"
        )
        head.append(f"i parts/wing{k}.mgf -t {k * 120} 0 0")
    mainp = multi / "main.mgf"
    files[mainp] = "\n".join(head) + "\n"
    frag = multi / "parts" / "wing4.mgf"
    files = {frag: files.pop(frag), **files}
    out.append(Scene("fragment (600 lines) of a multi-file scene", frag, 100, multi, files))
    for s in out:
        for path, t in s.files.items():
            path.write_text(t, encoding="utf-8")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--edits", type=int, default=30, help="edit sites per scene (two keystrokes each)"
    )
    ap.add_argument("--lines", type=int, default=59_000, help="size of the real-shaped scene")
    ap.add_argument("--compare", type=Path, action="append", default=[], metavar="CHECKOUT",
                    help="also run the server of another checkout (a worktree of an older "
                         "commit), scene by scene in the same run")  # fmt: skip
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        for s in scenes(Path(d), args.lines):
            for checkout in [*(c.resolve() for c in args.compare), REPO]:
                asyncio.run(bench(s, args.edits, "office" in s.label, checkout))
    return 0


if __name__ == "__main__":
    sys.exit(main())
