"""A real-shaped scene: what rad2mgf and CAD exports look like (names reused per face).

Published scenes differ from `synth.synthetic_scene` in ways that matter to an editor: vertex
names are reused for every face (`v0`..`v3` again and again), materials are defined once and
selected many times, geometry sits in `o` objects and `xf` blocks, and comments head sections.
"""

from __future__ import annotations

import random


def real_shaped_scene(lines: int = 60_000, seed: int = 7) -> str:
    rng = random.Random(seed)
    out = ["# real-shaped benchmark scene (rad2mgf style)", ""]
    materials = [f"mat{k}" for k in range(40)]
    for name in materials:
        x, y = rng.uniform(0.25, 0.4), rng.uniform(0.25, 0.4)
        out += [f"m {name} =", "\tc", f"\t\tcxy {x:.3f} {y:.3f}",
                f"\trd {rng.uniform(0.1, 0.8):.3f}", "\tsides 1"]  # fmt: skip
    obj = 0
    while len(out) < lines:
        obj += 1
        out += [f"# object {obj}", f"m {rng.choice(materials)}", f"o obj{obj}"]
        xf = rng.random() < 0.2
        if xf:
            tx, ty = rng.uniform(-9, 9), rng.uniform(-9, 9)
            out.append(f"xf -t {tx:.2f} {ty:.2f} 0 -rz {rng.randint(0, 359)}")
        x0, y0 = rng.uniform(-50, 50), rng.uniform(-50, 50)
        for face in range(rng.randint(4, 30)):
            z = face * 0.1
            for k, (dx, dy) in enumerate(((0, 0), (1, 0), (1, 1), (0, 1))):
                out += [f"v v{k} =", f"\tp {x0 + dx:.4f} {y0 + dy:.4f} {z:.4f}"]
                if face % 3 == 0:
                    out.append("\tn 0 0 1")
            out.append("f v0 v1 v2 v3")
        if xf:
            out.append("xf")
        out += ["o", ""]
    return "\n".join(out[:lines]) + "\n"
