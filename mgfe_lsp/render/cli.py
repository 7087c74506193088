"""`mgfe-render scene.mgfe -o thumb.png`: render a thumbnail, a frame or an animation."""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

from mgfe_lsp.render.engine import (
    MAX_PIXELS,
    MAX_QUALITY,
    MAX_SIDE,
    Options,
    RenderError,
    render_frame,
)

#: Most frames one command renders (an animation beyond is refused, not truncated).
MAX_FRAMES = 600

#: Exit statuses: a scene that cannot be rendered as asked (it depends on what the file
#: holds) is 1; 2 is for usage only (bad options, a missing input, an unwritable output).
OK, SCENE_FAILED, USAGE = 0, 1, 2


class _SceneFailure(Exception):
    """The scene (not the command line) stops the render: exit status 1."""


def _size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x", 1) if "x" in text.lower() else [text, text]
    sides = []
    for part in parts:
        part = part.strip()
        if not part.isdigit():
            raise argparse.ArgumentTypeError(
                f"size `{text}`: sides must be whole numbers 1..{MAX_SIDE}, as N or WxH "
                "(e.g. 256 or 320x240)"
            )
        sides.append(int(part))
    w, h = sides
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise argparse.ArgumentTypeError(f"size `{text}`: each side must be within 1..{MAX_SIDE}")
    if w * h > MAX_PIXELS:
        raise argparse.ArgumentTypeError(f"size `{text}`: more than {MAX_PIXELS} pixels")
    return w, h


def _frames(text: str) -> int:
    if not text.strip().isdigit() or not 1 <= int(text) <= MAX_FRAMES:
        raise argparse.ArgumentTypeError(
            f"frames `{text}`: must be a whole number within 1..{MAX_FRAMES}"
        )
    return int(text)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="mgfe-render",
        description="Render a thumbnail of an MGF/MGFE scene (PNG; several frames as APNG or GIF).",
    )
    p.add_argument("scene", help="the .mgf or .mgfe file")
    p.add_argument("-o", "--output", required=True, help="output .png (.gif for an animation)")
    p.add_argument("--size", type=_size, default=(256, 256), help="N or WxH (default 256)")
    p.add_argument("--camera", help="name of the MGFE camera (default: the first, else a fit)")
    p.add_argument("--time", type=float, help="animation time of the frame (default: start)")
    p.add_argument(
        "--frames",
        type=_frames,
        default=1,
        help="render this many frames over the animation's time range",
    )
    p.add_argument("--fps", type=float, default=12.0, help="frame rate of an animation")
    p.add_argument(
        "--tolerance",
        type=float,
        default=0.5,
        help="tessellation tolerance in pixels (default 0.5)",
    )
    p.add_argument(
        "--quality",
        type=int,
        default=1,
        help=f"1..{MAX_QUALITY}: samples per pixel side and light samples",
    )
    p.add_argument(
        "--method",
        choices=("auto", "raster", "embree", "analytic"),
        default="auto",
        help="visibility: auto = embree when embreex is installed, else raster",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    return p


class _Progress:
    def __init__(self, total: int, enabled: bool) -> None:
        self.total = total
        self.enabled = enabled and sys.stderr.isatty() or (enabled and total > 1)
        self.start = time.perf_counter()

    def update(self, done: int) -> None:
        if not self.enabled:
            return
        width = 30
        filled = int(width * done / max(self.total, 1))
        el = time.perf_counter() - self.start
        sys.stderr.write(
            f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{self.total} frames {el:.1f}s"
        )
        if done == self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
    except SystemExit as e:  # argparse's usage errors (status 2) and --help (0)
        return e.code if isinstance(e.code, int) else USAGE
    try:
        return _run(args)
    except _SceneFailure as e:
        print(f"mgfe-render: {args.scene}: {e}", file=sys.stderr)
        return SCENE_FAILED
    except RenderError as e:
        print(f"mgfe-render: {e}", file=sys.stderr)
        return USAGE
    except KeyboardInterrupt:
        return SCENE_FAILED
    except MemoryError:
        print(f"mgfe-render: {args.scene}: out of memory while rendering", file=sys.stderr)
        return SCENE_FAILED
    except Exception as e:  # noqa: BLE001 - a renderer bug must not look like a usage error
        print(
            f"mgfe-render: {args.scene}: internal error while rendering "
            f"({type(e).__name__}: {e}); please report it",
            file=sys.stderr,
        )
        return SCENE_FAILED


def _run(args: argparse.Namespace) -> int:
    from mgfe_lsp.render.animate import frame_transforms
    from mgfe_lsp.render.png import encode_animation, encode_png
    from mgfe_lsp.render.scene import load_scene

    w, h = args.size
    if not (math.isfinite(args.fps) and 0 < args.fps <= 100):
        raise RenderError(f"--fps {args.fps}: must be within (0, 100]")
    opts = Options(
        width=w,
        height=h,
        tolerance_px=args.tolerance,
        quality=args.quality,
        camera=args.camera,
        time=args.time,
        method=args.method,
    )
    opts.check()
    if not os.path.exists(args.scene):
        raise RenderError(f"{args.scene}: no such file")
    if not os.path.isfile(args.scene):
        raise RenderError(f"{args.scene}: not a regular file")
    scene = load_scene(None, args.scene)
    if scene.errors:
        print(
            f"mgfe-render: {args.scene}: {scene.errors} error(s) in the scene (see "
            "mgfe-lint); rendering what is valid",
            file=sys.stderr,
        )
    trange = scene.time_range()
    if args.frames > 1:
        if trange is None:
            raise _SceneFailure(
                "--frames needs an animated scene (it has no channel with keyframes)"
            )
        t0, t1 = trange
        times = [t0 + (t1 - t0) * k / (args.frames - 1) for k in range(args.frames)]
    else:
        times = [args.time if args.time is not None else (trange[0] if trange else 0.0)]
    progress = _Progress(len(times), not args.no_progress)
    images = []
    if args.camera is not None and args.camera not in scene.cameras:
        known = ", ".join(scene.camera_names) or "none"
        raise _SceneFailure(f"no camera `{args.camera}` in the scene (cameras: {known})")
    for k, t in enumerate(times):
        opts.time = t
        try:
            frame = render_frame(scene, opts, frame_transforms(scene, t))
        except RenderError as e:  # the options were checked above: the scene's doing
            raise _SceneFailure(str(e)) from None
        images.append(frame.display())
        progress.update(k + 1)
    if len(images) == 1:
        data = encode_png(images[0])
    else:
        data = encode_animation(images, args.output, args.fps)
    try:
        with open(args.output, "wb") as f:
            f.write(data)
    except OSError as e:
        print(f"mgfe-render: cannot write {args.output}: {e.strerror or e}", file=sys.stderr)
        return USAGE
    return OK


if __name__ == "__main__":
    sys.exit(main())
