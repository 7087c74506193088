"""The batched small-face path only ever says what the scalar path says: nothing to report."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.geometry import batch, check_primitives
from mgfe_lsp.geometry.checks import TransformInfo, analyse, lint_small_face
from mgfe_lsp.rules.geometry import FLOAT32_INFO, PRECISION_ERROR, PRECISION_WARN
from mgfe_lsp.semantics.checker import check_text
from mgfe_lsp.semantics.scene import Primitive, Vertex

coord = st.one_of(
    st.floats(-10, 10),
    st.sampled_from([0.0, 1.0, 1e-9, 1e7, -1e7, 1e12, math.nan, math.inf]),
)
point = st.tuples(coord, coord, coord)


def _transform(kind: int, s: float) -> np.ndarray:
    m = np.eye(4)
    if kind == 1:
        m[:3, 3] = (1e9, -3.0, 2.0)
    elif kind == 2:
        m[:3, :3] *= s
    elif kind == 3:
        m[0, 0] = -1.0  # a mirror
    elif kind == 4:
        m[2, 2] = 0.0  # singular
    return m


def _face(points: list[tuple[float, float, float]], m: np.ndarray) -> Primitive:
    vs = [Vertex(f"v{i}", p, None) for i, p in enumerate(points)]
    return Primitive("f", vs, [], m, bool(np.linalg.det(m[:3, :3]) < 0), False, "s.mgf", 0, 1)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.lists(point, min_size=3, max_size=4), min_size=1, max_size=12),
    st.integers(0, 4),
    st.sampled_from([1.0, 1e-8, 1e6]),
)
def test_batched_faces_are_the_scalar_path_with_nothing_to_report(faces, kind, s):
    m = _transform(kind, s)
    prims = [_face(f, m) for f in faces]
    # Regular quads and squares scaled far away, so the batch has something to decide.
    prims += [_face([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], m),
              _face([(1e6, 0, 0), (1e6 + 1e-2, 0, 0), (1e6, 1e-2, 0)], m)]  # fmt: skip
    batch._verdicts.clear()
    transforms = TransformInfo()
    handled, triangles = batch.small_faces(prims, transforms)
    expected = 0
    for i in handled:
        out: list = []
        assert lint_small_face(prims[i], transforms, out) == len(prims[i].vertices) - 2
        assert out == []
        expected += len(prims[i].vertices) - 2
    assert triangles == expected
    # The cache answers the second time exactly as the arrays did the first.
    assert batch.small_faces(prims, transforms) == (handled, triangles)


def test_batch_decides_the_common_faces():
    text = "".join(
        f"v a{i} =\n  p {i} 0 0\nv b{i} =\n  p {i + 1} 0 0\nv c{i} =\n  p {i + 1} 1 0\n"
        f"v d{i} =\n  p {i} 1 0\nf a{i} b{i} c{i} d{i}\nf a{i} b{i} c{i}\n"
        for i in range(50)
    )
    r = check_text(text + "v w =\n  p 0 0 1\nf a0 b0 w c0\n", "s.mgf")
    handled, triangles = batch.small_faces(r.primitives, TransformInfo())
    assert len(handled) == 100 and triangles == 150
    # The warped quad is left to the scalar path, which still reports it (or not) as before.
    assert len(r.primitives) == 101 and 100 not in handled
    assert check_primitives(r.primitives) == check_primitives(r.primitives[100:])


normal = st.one_of(
    st.none(),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)),
    st.sampled_from([(0.0, 0.0, 1.0), (math.nan, 0.0, 1.0), (0.0, math.inf, 0.0)]),
)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(point, normal), min_size=3, max_size=4),
    st.integers(0, 4),
    st.sampled_from([1.0, 1e-8, 1e6]),
)
def test_the_lint_fast_path_finds_what_the_general_path_finds(corners, kind, s):
    # Vertex normals (every vertex of a smoothed mesh has one) included: on the lint path a
    # face's normals count only for being finite.
    m = _transform(kind, s)
    vs = [Vertex(f"v{i}", p, n) for i, (p, n) in enumerate(corners)]
    prim = Primitive("f", vs, [], m, bool(np.linalg.det(m[:3, :3]) < 0), False, "s.mgf", 0, 1)
    transforms = TransformInfo()
    fast: list = []
    if lint_small_face(prim, transforms, fast) is None:
        return  # left to the general path
    _, found = analyse(prim, checked=True, transforms=transforms)
    # Precision is judged on the smallest edge against the largest coordinate, the general
    # path's coordinate taken from the face's box: compare it away from the thresholds.
    world = [m[:3, :3] @ np.array(p) + m[:3, 3] for p, _ in corners]
    pts = [np.array(p) for p, _ in corners]
    edge = min(float(np.linalg.norm(b - a)) for a, b in zip(pts, pts[1:] + pts[:1], strict=True))
    stretch = s if kind == 2 else 1.0  # the transform's smallest singular value
    ratio = edge * stretch / max(float(np.abs(w).max()) for w in world)
    near = any(0.1 < ratio / th < 10 for th in (PRECISION_ERROR, PRECISION_WARN, FLOAT32_INFO))
    skip = {"MG614", "MG620"} if near else set()
    assert [(d.code, d.message) for d in fast if d.code not in skip] == [
        (d.code, d.message) for d in found if d.code not in skip
    ]


def test_faces_with_vertex_normals_are_decided_in_arrays():
    # A smoothed mesh: every vertex has a normal. Those faces used to take the general path
    # one by one (about 0.1 ms each); a non-finite normal still does, and is reported.
    text = "".join(
        f"v a{i} =\n  p {i} 0 0\n  n 0 0 1\nv b{i} =\n  p {i + 1} 0 0\n  n 0 .1 1\n"
        f"v c{i} =\n  p {i + 1} 1 0\n  n 0 0 1\nf a{i} b{i} c{i}\n"
        for i in range(20)
    )
    r = check_text(text, "s.mgf")
    handled, triangles = batch.small_faces(r.primitives, TransformInfo())
    assert len(handled) == 20 and triangles == 20
    bad = r.primitives[0]
    bad.vertices[0] = Vertex("x", (0.0, 0.0, 0.0), (math.nan, 0.0, 1.0))
    handled, _ = batch.small_faces(r.primitives, TransformInfo())
    assert 0 not in handled and len(handled) == 19
    assert lint_small_face(bad, TransformInfo(), []) is None
    codes = [d.code for d in check_primitives(r.primitives)]
    assert codes and set(codes) == {analyse(bad, checked=True)[1][0].code}
