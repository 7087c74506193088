"""Mitsuba 3 (scalar_rgb, volpath) as the reference for bounded and grid media.

The scene is our own tessellated one, so geometry is identical: every surface becomes a
Mitsuba mesh with a diffuse BSDF (two-sided where MGF's material is), emitters become area
lights with the same radiance, and each medium becomes a null-BSDF box (its solid's world
bounding box; use rectprism media) with a homogeneous or heterogeneous interior. The phase
function is `hg`, or a `tabphase` for Schlick and Schlick2 (Mitsuba has no Schlick).
`max_depth=2` limits volpath to direct light and single scattering, our model.
"""

from __future__ import annotations

import math

import numpy as np

from mgfe_lsp.render.camera import Camera
from mgfe_lsp.render.media import phase, volumes
from mgfe_lsp.render.scene import RenderScene, build_mesh


def _mi():  # type: ignore[no-untyped-def]
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    return mi


def _mesh(mi, name: str, tris: np.ndarray, bsdf, emitter=None):  # type: ignore[no-untyped-def]
    v = tris.reshape(-1, 3)
    f = np.arange(len(v), dtype=np.uint32).reshape(-1, 3)
    props = mi.Properties()
    props["bsdf"] = bsdf
    if emitter is not None:
        props["emitter"] = emitter
    m = mi.Mesh(
        name,
        vertex_count=len(v),
        face_count=len(f),
        has_vertex_normals=False,
        has_vertex_texcoords=False,
        props=props,
    )
    p = mi.traverse(m)
    p["vertex_positions"] = type(p["vertex_positions"])(v.astype(np.float32).ravel())
    p["faces"] = type(p["faces"])(f.ravel())
    p.update()
    return m


def _phase_dict(medium) -> dict:  # type: ignore[no-untyped-def]
    if medium.phf_type == "Henyey-Greenstein":
        return {"type": "hg", "g": float(medium.k)}
    if medium.phf_type in ("Schlick", "Schlick2"):
        c = np.linspace(-1, 1, 1024)
        vals = phase(medium, c)
        return {"type": "tabphase", "values": ", ".join(f"{x:.8g}" for x in vals)}
    return {"type": "isotropic"}


def render_mitsuba(scene: RenderScene, cam: Camera, spp: int, seed: int = 0) -> np.ndarray:
    """Linear RGB (H, W, 3) of the scene at `cam`'s view."""
    mi = _mi()
    mesh = build_mesh(scene, cam, 0.25)
    d: dict = {"type": "scene", "integrator": {"type": "volpath", "max_depth": 2}}
    target = cam.eye + cam.forward
    d["sensor"] = {
        "type": "perspective",
        "fov": cam.hfov_deg,
        "fov_axis": "x",
        "to_world": mi.ScalarTransform4f().look_at(
            origin=cam.eye.tolist(), target=target.tolist(), up=cam.up.tolist()
        ),
        "film": {
            "type": "hdrfilm",
            "width": cam.width,
            "height": cam.height,
            "rfilter": {"type": "box"},
            "pixel_format": "rgb",
        },
        "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
    }
    for mi_index, m in enumerate(scene.materials):
        sel = mesh.material == mi_index
        if not np.any(sel):
            continue
        rho = np.clip(m.rd, 0, 1).tolist()
        bsdf = mi.load_dict({"type": "diffuse", "reflectance": {"type": "rgb", "value": rho}})
        if m.sides == 2:
            bsdf = mi.load_dict(
                {
                    "type": "twosided",
                    "material": {
                        "type": "diffuse",
                        "reflectance": {"type": "rgb", "value": rho},
                    },
                }
            )
        emitter = None
        if m.emitter:
            emitter = mi.load_dict(
                {"type": "area", "radiance": {"type": "rgb", "value": m.emit.tolist()}}
            )
        d[f"surface{mi_index}"] = _mesh(mi, f"surface{mi_index}", mesh.tris[sel], bsdf, emitter)
    for k, v in enumerate(volumes(scene)):
        m = v.medium
        if v.kind is None:
            raise ValueError("fullspace media are compared against Radiance, not Mitsuba")
        centre = 0.5 * (v.lo + v.hi)
        half = 0.5 * (v.hi - v.lo)
        box = mi.ScalarTransform4f().translate(centre.tolist()).scale(half.tolist())
        if v.homogeneous:
            med = {
                "type": "homogeneous",
                "sigma_t": float(m.kt),
                "albedo": float(m.albedo),
                "phase": _phase_dict(m),
            }
        else:
            grid_to_world = (
                mi.ScalarTransform4f().translate(v.lo.tolist()).scale((v.hi - v.lo).tolist())
            )
            kt = v.kt_grid if v.kt_grid is not None else np.ones((1, 1, 1))
            al = v.albedo_grid if v.albedo_grid is not None else np.ones((1, 1, 1))
            med = {
                "type": "heterogeneous",
                "sigma_t": {
                    "type": "gridvolume",
                    "filter_type": "nearest",
                    "to_world": grid_to_world,
                    "grid": mi.VolumeGrid(kt[..., None].astype(np.float32)),
                },
                "scale": float(m.kt),
                "albedo": {
                    "type": "gridvolume",
                    "filter_type": "nearest",
                    "to_world": grid_to_world,
                    "grid": mi.VolumeGrid((al * m.albedo)[..., None].astype(np.float32)),
                },
                "phase": _phase_dict(m),
            }
        d[f"medium{k}"] = {
            "type": "cube",
            "to_world": box,
            "bsdf": {"type": "null"},
            "interior": mi.load_dict(med),
        }
    sc = mi.load_dict(d)
    img = np.array(mi.render(sc), dtype=np.float64)[..., :3]
    return img


def mitsuba_available() -> bool:
    try:
        _mi()
    except Exception:  # noqa: BLE001 - any failure to load means no reference
        return False
    return True


__all__ = ["math", "mitsuba_available", "render_mitsuba"]
