"""`mgfe-render scene.mgfe -o thumb.png`: render a thumbnail, a frame or an animation."""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

from mgfe_lsp.render.engine import MAX_QUALITY, Options, RenderError, render_frame

#: Most frames one command renders (an animation beyond is refused, not truncated).
MAX_FRAMES = 600


def _size(text: str) -> tuple[int, int]:
    try:
        if "x" in text.lower():
            w, h = text.lower().split("x", 1)
            return int(w), int(h)
        n = int(text)
        return n, n
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"size `{text}`: use N or WxH, e.g. 256 or 320x240"
        ) from None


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
        type=int,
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
    args = _parser().parse_args(argv)
    from mgfe_lsp.render.animate import frame_transforms
    from mgfe_lsp.render.png import encode_animation, encode_png
    from mgfe_lsp.render.scene import load_scene

    w, h = args.size
    try:
        if not 1 <= args.frames <= MAX_FRAMES:
            raise RenderError(f"--frames {args.frames}: must be within 1..{MAX_FRAMES}")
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
        if not os.path.isfile(args.scene):
            raise RenderError(f"{args.scene}: no such file")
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
                raise RenderError("--frames needs an animated scene (no channel with keyframes)")
            t0, t1 = trange
            times = [t0 + (t1 - t0) * k / (args.frames - 1) for k in range(args.frames)]
        else:
            times = [args.time if args.time is not None else (trange[0] if trange else 0.0)]
        progress = _Progress(len(times), not args.no_progress)
        images = []
        frame = None
        for k, t in enumerate(times):
            opts.time = t
            frame = render_frame(scene, opts, frame_transforms(scene, t))
            images.append(frame.display())
            progress.update(k + 1)
        if len(images) == 1:
            data = encode_png(images[0])
        else:
            data = encode_animation(images, args.output, args.fps)
        with open(args.output, "wb") as f:
            f.write(data)
    except RenderError as e:
        print(f"mgfe-render: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"mgfe-render: {e}", file=sys.stderr)
        return 2
    assert frame is not None
    return 0


if __name__ == "__main__":
    sys.exit(main())
