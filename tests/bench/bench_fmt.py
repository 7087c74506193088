"""Benchmark: parse vs format on a synthetic 100k-line scene (run as a script).

`format_text` parses the input once, renders, and parses the result once more for the
equivalence check (`engine.check`: the entity streams of both parses are compared); the check
costs exactly one extra parse and is skipped when the text is already formatted.
"""

from __future__ import annotations

import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from mgfe_lsp.fmt import FormatOptions, format_text  # noqa: E402
from mgfe_lsp.syntax import parser as parser_mod  # noqa: E402
from mgfe_lsp.syntax.parser import Parser  # noqa: E402


def scene(lines: int, seed: int = 1) -> str:
    rng = random.Random(seed)
    out: list[str] = ["# synthetic benchmark scene"]
    nv = 0
    while len(out) < lines:
        r = rng.random()
        if r < 0.02:
            out += [f"m mat{len(out)} =", "c", f"cxy {rng.random():.3f} {rng.random():.3f}"]
            out.append(f"rd {rng.random():.3f}")
        elif r < 0.05:
            out.append(f"# comment {len(out)}  ")
        elif r < 0.07:
            out.append("")
        elif r < 0.75 or nv < 8:
            x, y, z = (f"{rng.uniform(-100, 100):.4f}" for _ in range(3))
            out += [f"v v{nv} =", f"\tp {x}   {y} {z}"]
            nv += 1
        elif r < 0.98:
            k = rng.randint(3, 8)
            ids = " ".join(f"v{rng.randrange(nv)}" for _ in range(k))
            out.append(f"f {ids}")
        else:
            ids = [f"v{rng.randrange(nv)}" for _ in range(40)]
            out.append("f " + " ".join(ids[:20]) + " \\\n    " + " ".join(ids[20:]))
    return "\n".join(out[:lines]) + "\n"


def best(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        parser_mod._default = None  # cold per-line cache, as for a file opened the first time
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    text = scene(100_000)
    n = text.count("\n")
    # A fresh parser each run: the per-line cache would otherwise make repeats free.
    t_parse = best(lambda: Parser().parse(text, path="bench.mgf"))
    t_fmt = best(lambda: format_text(text, FormatOptions(), path="bench.mgf"))
    formatted = format_text(text, FormatOptions(), path="bench.mgf")
    t_noop = best(lambda: format_text(formatted, FormatOptions(), path="bench.mgf"))
    print(f"lines:                   {n}")
    print(f"parse:                   {t_parse:.3f} s  {n / t_parse:,.0f} lines/s")
    print(f"format (parse+render+check parse): {t_fmt:.3f} s  {n / t_fmt:,.0f} lines/s")
    print(f"format / parse:          {t_fmt / t_parse:.2f}")
    print(f"format, already formatted (no check parse): {t_noop:.3f} s")


if __name__ == "__main__":
    main()
