"""Real-shaped benchmark scenes: what published MGF scenes (office and daylighting models
exported from CAD and Radiance) are made of, in their proportions.

* named materials with `cxy` colours, some redefined later (`m name =` again) and reselected
  by name many times;
* walls and floors as grids of planar quads that share their vertices;
* windows: faces with a seam hole (the outer contour, a seam to the hole, the hole backwards);
* some non-planar faces (a corner lifted by a few per cent of the edge);
* furniture as `xf` blocks inside `o` objects, and a fixture file included with transforms;
* comments, and long faces continued over several lines with `\\`;
* a few spheres, cylinders and rings (lamps, pipes, fittings).

`real_shaped_scene(lines)` returns the main file's text and the files it includes.
"""

from __future__ import annotations

import math
import random

FIXTURE = """\
# ceiling fixture: a lamp housing and its diffuser
o fixture
m housing
v fx0 =
  p -.3 -.3 0
v fx1 =
  p .3 -.3 0
v fx2 =
  p .3 .3 0
v fx3 =
  p -.3 .3 0
f fx0 fx1 fx2 fx3
v fxc =
  p 0 0 -.05
  n 0 0 -1
m diffuser
ring fxc 0 .25
o
"""


class _Writer:
    def __init__(self, rng: random.Random) -> None:
        self.out: list[str] = []
        self.rng = rng
        self.nv = 0

    def vertex(self, x: float, y: float, z: float) -> str:
        name = f"v{self.nv}"
        self.nv += 1
        self.out.append(f"v {name} =")
        self.out.append(f"\tp {x:.6f} {y:.6f} {z:.6f}")
        return name

    def face(self, names: list[str]) -> None:
        if len(names) <= 8:
            self.out.append("f " + " ".join(names))
            return
        # Exporters wrap long faces with continuations.
        rows = [" ".join(names[i : i + 6]) for i in range(0, len(names), 6)]
        self.out.append("f " + " \\\n\t".join(rows))


def _materials(w: _Writer, n: int) -> list[str]:
    names = []
    for i in range(n):
        name = f"mat_{i}"
        names.append(name)
        x, y = 0.25 + 0.2 * w.rng.random(), 0.25 + 0.2 * w.rng.random()
        w.out += [
            f"m {name} =",
            "\tc",
            f"\t\tcxy {x:.4f} {y:.4f}",
            f"\trd {0.05 + 0.85 * w.rng.random():.3f}",
        ]
        if i % 5 == 0:
            w.out.append(f"\trs {0.02 + 0.05 * w.rng.random():.3f} .05")
    return names


def _wall(w: _Writer, x0: float, y0: float, z0: float, nx: int, nz: int) -> None:
    """A grid of (nx x nz) planar quads in a vertical plane, sharing vertices."""
    grid = [
        [w.vertex(x0 + i * 0.5, y0, z0 + k * 0.5) for i in range(nx + 1)] for k in range(nz + 1)
    ]
    for k in range(nz):
        for i in range(nx):
            w.face([grid[k][i], grid[k][i + 1], grid[k + 1][i + 1], grid[k + 1][i]])


def _window(w: _Writer, x0: float, y0: float, z0: float) -> None:
    """A wall panel with a seam hole for the window."""
    o = [w.vertex(x0, y0, z0), w.vertex(x0 + 3, y0, z0), w.vertex(x0 + 3, y0, z0 + 2.5),
         w.vertex(x0, y0, z0 + 2.5)]  # fmt: skip
    h = [w.vertex(x0 + 1, y0, z0 + 0.9), w.vertex(x0 + 2, y0, z0 + 0.9),
         w.vertex(x0 + 2, y0, z0 + 2.0), w.vertex(x0 + 1, y0, z0 + 2.0)]  # fmt: skip
    w.face([*o, o[0], h[0], h[3], h[2], h[1], h[0]])


def _warped(w: _Writer, x0: float, y0: float) -> None:
    """A quad with one corner lifted: a non-planar face."""
    lift = 0.02 + 0.05 * w.rng.random()
    w.face([w.vertex(x0, y0, 0), w.vertex(x0 + 1, y0, 0), w.vertex(x0 + 1, y0 + 1, lift),
            w.vertex(x0, y0 + 1, 0)])  # fmt: skip


def _desk(w: _Writer, k: int, x: float, y: float) -> None:
    w.out.append(f"xf -rz {90 * (k % 4)} -t {x:.3f} {y:.3f} 0")
    w.out.append(f"o desk{k}")
    top = [w.vertex(0, 0, 0.72), w.vertex(1.6, 0, 0.72), w.vertex(1.6, 0.8, 0.72),
           w.vertex(0, 0.8, 0.72)]  # fmt: skip
    w.face(top)
    for lx, ly in ((0.05, 0.05), (1.55, 0.05), (1.55, 0.75), (0.05, 0.75)):
        a, b = w.vertex(lx, ly, 0), w.vertex(lx, ly, 0.72)
        w.out.append(f"cyl {a} .025 {b}")
    w.out.append("o")
    w.out.append("xf")


def real_shaped_scene(lines: int = 59_000, seed: int = 7) -> tuple[str, dict[str, str]]:
    """(main text, {relative path: text} of the files it includes) of about `lines` lines."""
    rng = random.Random(seed)
    w = _Writer(rng)
    w.out += ["# office floor, exported from a CAD model", "# units: metres", ""]
    mats = _materials(w, 60)
    w.out += ["m housing =", "\tc", "\t\tcxy .33 .33", "\trd .8",
              "m diffuser =", "\tc", "\t\tcxy .31 .32", "\trd .1", "\ted 40"]  # fmt: skip
    room = 0
    while len(w.out) < lines - 40:
        room += 1
        ox, oy = 12.0 * (room % 10), 12.0 * (room // 10)
        w.out += ["", f"# ---- room {room}", f"o room{room}"]
        w.out.append(f"m {mats[rng.randrange(len(mats))]}")
        _wall(w, ox, oy, 0, 20, 6)
        w.out.append(f"m {mats[rng.randrange(len(mats))]}")
        _wall(w, ox, oy + 10, 0, 20, 6)
        for k in range(3):
            _window(w, ox + 3.2 * k, oy + 0.01, 0)
        w.out.append(f"m {mats[rng.randrange(len(mats))]}")
        for k in range(4):
            _warped(w, ox + 2 * k, oy + 4)
        for k in range(6):
            w.out.append(f"m {mats[rng.randrange(len(mats))]}")
            _desk(w, room * 10 + k, ox + 2 + 1.8 * k, oy + 6)
        for k in range(4):
            w.out.append(f"i fixture.mgf -t {ox + 2 + 3 * k:.2f} {oy + 5:.2f} 2.7")
        lamp = w.vertex(ox + 6, oy + 5, 1.8)
        w.out.append(f"sph {lamp} .1")
        if room % 3 == 0:  # a redefinition, as exporters write when a layer changes
            m = mats[rng.randrange(len(mats))]
            w.out += [f"m {m} =", "\tc", f"\t\tcxy {0.3 + 0.03 * rng.random():.4f} .33", "\trd .4"]
        w.out.append("o")
    return "\n".join(w.out) + "\n", {"fixture.mgf": FIXTURE}


def write_real_shaped(directory: str, lines: int = 59_000, seed: int = 7) -> str:
    """Write the scene and its includes into `directory`; the main file's path."""
    from pathlib import Path

    main, parts = real_shaped_scene(lines, seed)
    root = Path(directory)
    for name, text in parts.items():
        (root / name).write_text(text)
    path = root / "office.mgf"
    path.write_text(main)
    return str(path)


def primitive_scene(lines: int = 100_000, seed: int = 3) -> str:
    """The synthetic quad scene with primitives mixed in (a sphere, a cylinder, a ring and a
    cone per 50 quads), about `lines` lines."""
    rng = random.Random(seed)
    out = ["# synthetic benchmark scene with primitives", "m grey =", "  c", "  rd .5"]
    q = 0
    while len(out) < lines:
        x0, y0, z0 = rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0, 3)
        names = []
        for k, (dx, dy) in enumerate(((0, 0), (1, 0), (1, 1), (0, 1))):
            names.append(f"v{q}.{k}")
            out += [f"v v{q}.{k} =", f"\tp {x0 + dx:.4f} {y0 + dy:.4f} {z0:.3f}"]
        out.append("f " + " ".join(names))
        if q % 50 == 0:
            c, t = f"c{q}", f"t{q}"
            out += [f"v {c} =", f"\tp {x0:.4f} {y0:.4f} {z0 + 2:.3f}", "\tn 0 0 1"]
            out += [f"v {t} =", f"\tp {x0:.4f} {y0:.4f} {z0 + 3:.3f}"]
            out += [f"sph {c} .3", f"cyl {c} .1 {t}", f"ring {c} .2 .4", f"cone {c} .3 {t} .1"]
        q += 1
    return "\n".join(out[:lines]) + "\n"


def smooth_mesh_scene(lines: int = 60_000, seed: int = 11) -> str:
    """A smoothed triangle mesh as mesh converters write it (obj2mgf, rad2mgf of a smoothed
    mesh): every vertex has a normal, and each vertex is shared by six triangles."""
    rng = random.Random(seed)
    out = ["# smoothed terrain mesh: vertices with normals", "m ground =", "\tc", "\trd .3"]
    # About 4 lines per grid vertex (v, p, n and two triangles for every three lines).
    side = max(2, int((lines / 5) ** 0.5))
    heights = [[rng.uniform(0, 0.3) for _ in range(side)] for _ in range(side)]
    for j in range(side):
        for i in range(side):
            h = heights[j][i]
            gx = heights[j][min(i + 1, side - 1)] - heights[j][max(i - 1, 0)]
            gy = heights[min(j + 1, side - 1)][i] - heights[max(j - 1, 0)][i]
            n = (-gx, -gy, 1.0)
            out += [f"v g{j}.{i} =", f"\tp {i * 0.5:.4f} {j * 0.5:.4f} {h:.4f}",
                    f"\tn {n[0]:.4f} {n[1]:.4f} {n[2]:.4f}"]  # fmt: skip
    for j in range(side - 1):
        for i in range(side - 1):
            a, b, c, d = f"g{j}.{i}", f"g{j}.{i + 1}", f"g{j + 1}.{i + 1}", f"g{j + 1}.{i}"
            out += [f"f {a} {b} {c}", f"f {a} {c} {d}"]
    return "\n".join(out) + "\n"


def floor_plan_scene(lines: int = 60_000, seed: int = 13) -> str:
    """Rooms as architects' models have them: L- and U-shaped floors and ceilings (6 to 12
    corners, concave), walls with windows as seam holes and as `fh` holes, octagonal columns
    (8-corner faces), all planar."""
    rng = random.Random(seed)
    w = _Writer(rng)
    w.out += ["# floor plan: concave rooms, walls with openings", "m plaster =", "\tc",
              "\trd .7", "m glass =", "\tc", "\trd .05"]  # fmt: skip
    room = 0
    while len(w.out) < lines:
        ox, oy = 15.0 * (room % 20), 15.0 * (room // 20)
        room += 1
        w.out += [f"o room{room}", "m plaster"]
        notches = rng.randint(0, 2)
        # The floor outline (counter-clockwise), a notch cut from the top edge per step.
        top = [(10.0, 8.0)]
        for k in range(notches):
            right = 8.0 - 4 * k
            top += [(right, 8.0), (right, 5.0), (right - 2, 5.0), (right - 2, 8.0)]
        outline = [(0.0, 0.0), (10.0, 0.0), *top, (0.0, 8.0)]
        for z in (0.0, 3.0):
            names = [w.vertex(ox + x, oy + y, z) for x, y in outline]
            w.face(names if z else names[::-1])
        for k in range(2):  # a wall with a window: one `f` with a seam, or an `fh`
            x0 = ox + 5 * k
            o = [w.vertex(x0, oy, 0), w.vertex(x0 + 5, oy, 0), w.vertex(x0 + 5, oy, 3),
                 w.vertex(x0, oy, 3)]  # fmt: skip
            h = [w.vertex(x0 + 1, oy, 1), w.vertex(x0 + 1, oy, 2.2),
                 w.vertex(x0 + 4, oy, 2.2), w.vertex(x0 + 4, oy, 1)]  # fmt: skip
            if k:
                w.out.append("fh " + " ".join(o) + " - " + " ".join(h))
            else:
                w.face([*o, o[0], *h, h[0]])
        for c in range(2):  # octagonal columns: a floor and a ceiling cap each
            cx, cy = ox + 2 + 5 * c, oy + 3
            for z in (0.01, 2.99):
                ring = [
                    w.vertex(cx + 0.2 * math.cos(a), cy + 0.2 * math.sin(a), z)
                    for a in (math.pi * i / 4 for i in range(8))
                ]
                w.face(ring)
        w.out.append("o")
    return "\n".join(w.out) + "\n"


def defect_scene(n: int = 400, seed: int = 5) -> str:
    """Geometry the checker cannot judge and the geometry checks can: bow-tie quads, tiny
    faces far from the origin, and enough spheres that fine tolerances exceed the budget."""
    rng = random.Random(seed)
    out = ["m grey =", "  c", "  rd .5"]
    for i in range(n):
        x, y = rng.uniform(-20, 20), rng.uniform(-20, 20)
        if i % 4 == 0:  # a bow tie: edges cross
            corners = ((0, 0), (1, 1), (1, 0), (0, 1))
        else:
            corners = ((0, 0), (1, 0), (1, 1), (0, 1))
        names = []
        for k, (dx, dy) in enumerate(corners):
            names.append(f"q{i}.{k}")
            out += [f"v q{i}.{k} =", f"\tp {x + dx:.4f} {y + dy:.4f} 0"]
        out.append("f " + " ".join(names))
        if i % 10 == 0:  # a 1e-6 triangle at 1e3: few digits left in float32
            out += [f"v t{i}.0 =", f"\tp {1000 + i} 1000 0", f"v t{i}.1 =",
                    f"\tp {1000 + i}.000001 1000 0", f"v t{i}.2 =", f"\tp {1000 + i} 1000.000001 0",
                    f"f t{i}.0 t{i}.1 t{i}.2"]  # fmt: skip
        out += [f"v c{i} =", f"\tp {x:.4f} {y:.4f} 2", f"sph c{i} {rng.uniform(0.5, 3):.3f}"]
    return "\n".join(out) + "\n"
