"""The synthetic benchmark scene (`v name =` / `p x y z` / ... / `f a b c d`) and a timer."""

from __future__ import annotations

import gc
import random
import time
from collections.abc import Callable


def synthetic_scene(lines: int = 100_000, seed: int = 1) -> str:
    """About `lines` lines of valid MGF: materials, vertices with positions, quads."""
    rng = random.Random(seed)
    out: list[str] = ["# synthetic benchmark scene", "m grey =", "  c", "  rd .5", ""]
    quad = 0
    while len(out) < lines:
        names = []
        # One height per quad keeps every face planar, as real scenes' faces are.
        x0, y0, z0 = rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0, 3)
        for k, (dx, dy) in enumerate(((0, 0), (1, 0), (1, 1), (0, 1))):
            name = f"v{quad}.{k}"
            names.append(name)
            out.append(f"v {name} =")
            out.append(f"\tp {x0 + dx:.4f} {y0 + dy:.4f} {z0:.3f}")
        out.append("f " + " ".join(names))
        quad += 1
        if quad % 500 == 0:
            out.append(f"# block {quad // 500}")
            out.append("m grey")
    return "\n".join(out[:lines]) + "\n"


def timed(fn: Callable[[], object]) -> float:
    """Wall time of `fn()` plus the young-generation collection it leaves pending."""
    gc.collect()
    t = time.perf_counter()
    result = fn()
    gc.collect(0)
    elapsed = time.perf_counter() - t
    del result
    return elapsed
