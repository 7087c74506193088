"""Scenes that grow along one input dimension at a time (for the scaling tests and benches).

Each `make(n)` returns MGF text whose size is proportional to `n` along its dimension and
constant along the others: the words of one line, the lines, the entities, the includes, the
array instances, the findings.
"""

from __future__ import annotations

from pathlib import Path


def long_face(n: int) -> str:
    """One planar, convex face of `n` vertices (n words on one line)."""
    import math

    out = []
    for i in range(n):
        a = 2 * math.pi * i / n
        out.append(f"v v{i} =\n  p {math.cos(a):.9f} {math.sin(a):.9f} 0\n")
    out.append("f " + " ".join(f"v{i}" for i in range(n)) + "\n")
    return "".join(out)


def long_spectra(n: int) -> str:
    """A few `cspec` lines of `n` values each."""
    lines = ["c"]
    for k in range(4):
        lines.append("cspec 380 780 " + " ".join(str((i + k) % 9 + 1) for i in range(n)))
    return "\n".join(lines) + "\n"


def many_lines(n: int) -> str:
    """About `n` lines of quads sharing a material."""
    out = ["m grey =", "  c", "  rd .5"]
    q = 0
    while len(out) < n:
        for k, (dx, dy) in enumerate(((0, 0), (1, 0), (1, 1), (0, 1))):
            out.append(f"v q{q}.{k} =")
            out.append(f"  p {q + dx} {dy} 0")
        out.append(f"f q{q}.0 q{q}.1 q{q}.2 q{q}.3")
        q += 1
    return "\n".join(out[:n]) + "\n"


def many_entities(n: int) -> str:
    """`n` named materials with xy colours, each used by a sphere (names never repeat)."""
    out = ["v c =", "  p 0 0 0"]
    for i in range(n):
        out.append(f"m mat{i} =\n  c\n    cxy {0.2 + (i % 37) / 200:.3f} .33\n  rd .5")
        out.append(f"sph c {1 + i % 5}")
    return "\n".join(out) + "\n"


def many_instances(n: int) -> str:
    """One triangle and one sphere in an `xf -a n` array."""
    return (
        "v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\n"
        f"xf -a {n} -t 2 0 0\nf a b c\nsph a .5\nxf\n"
    )


def many_findings(n: int) -> str:
    """`n` materials defined and never used: one finding each."""
    return "".join(f"m unused{i} =\n  c\n  rd .5\n" for i in range(n))


def write_includes(root: Path, n: int) -> Path:
    """A scene that includes `n` fragments (each a quad with its own vertices)."""
    lines = []
    for i in range(n):
        (root / f"part{i}.mgf").write_text(
            "".join(f"v p{k} =\n  p {k % 2} {k // 2} {i}\n" for k in range(4)) + "f p0 p1 p3 p2\n"
        )
        lines.append(f"i part{i}.mgf")
    main = root / "main.mgf"
    main.write_text("\n".join(lines) + "\n")
    return main
