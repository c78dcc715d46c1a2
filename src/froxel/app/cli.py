"""The ``froxel`` command line: render, info (and the commands later issues add)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from froxel.errors import FroxelError

EXIT_USAGE = 2


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 640x480, not {text!r}") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError("size must be positive")
    return w, h


def add_render_options(p: argparse.ArgumentParser) -> None:
    """Options shared by ``render`` and ``view``."""
    from froxel.render.passes.options import BRDF_MODELS, DIFFUSE_MODELS
    from froxel.render.passes.tonemap import TONEMAPPERS
    from froxel.render.techniques import TECHNIQUES
    from froxel.scene.environment import Background, Environment

    p.add_argument("scene", help="a .gltf or .glb file, or builtin:NAME (spheres, cornell, ...)")
    p.add_argument("--size", type=_size, default=(640, 480), metavar="WxH")
    p.add_argument("--technique", choices=list(TECHNIQUES), default="forward")
    p.add_argument("--brdf", choices=list(BRDF_MODELS), default="gltf-ms")
    p.add_argument("--diffuse", choices=list(DIFFUSE_MODELS), default="lambert")
    p.add_argument(
        "--exposure",
        type=float,
        default=0.0,
        metavar="EV",
        help="EV100: the image is scaled by 1 / (1.2 * 2^EV) (default 0)",
    )
    p.add_argument("--tonemap", choices=list(TONEMAPPERS), default="aces")
    p.add_argument(
        "--camera",
        type=int,
        default=None,
        metavar="N",
        help="the scene's N-th glTF camera (default: the first, else auto framing)",
    )
    p.add_argument(
        "--default-light",
        choices=["auto", "on", "off"],
        default="auto",
        help="add a directional light of pi lux over the camera's shoulder "
        "(auto: only when the scene has no lights and --env is none)",
    )
    p.add_argument(
        "--env",
        default="sky",
        metavar="SPEC",
        help=f"environment light: {Environment.SPEC_HELP} (default: the procedural sky)",
    )
    p.add_argument(
        "--env-intensity",
        type=float,
        default=1.0,
        metavar="X",
        help="scale of the environment's radiance (and the sky's sun)",
    )
    p.add_argument(
        "--env-rotation",
        type=float,
        default=0.0,
        metavar="DEG",
        help="turn the environment about +Y by DEG degrees",
    )
    p.add_argument(
        "--background",
        type=Background.parse,
        default=Background(),
        metavar="MODE",
        help=f"{Background.SPEC_HELP}: what shows where no surface is (default: env)",
    )
    p.add_argument("--debug", action="store_true", help="show Python tracebacks")


def load_scene(spec: str) -> object:
    from froxel.scene import load_builtin

    if spec.startswith("builtin:"):
        return load_builtin(spec.split(":", 1)[1])
    from froxel.scene.gltf import load_gltf

    return load_gltf(spec)


def _renderer(args: argparse.Namespace) -> object:
    from froxel.render.renderer import Renderer

    return Renderer(
        size=args.size,
        technique=args.technique,
        brdf=args.brdf,
        diffuse=args.diffuse,
        tonemap=args.tonemap,
        exposure=args.exposure,
        default_light=args.default_light,
        env=args.env,
        env_intensity=args.env_intensity,
        env_rotation=args.env_rotation,
        background=args.background,
    )


def cmd_render(args: argparse.Namespace) -> int:
    from froxel.io import write_hdr, write_png
    from froxel.render.renderer import Renderer
    from froxel.scene.types import Scene

    scene = load_scene(args.scene)
    assert isinstance(scene, Scene)
    renderer = _renderer(args)
    assert isinstance(renderer, Renderer)
    want_aovs = args.aov_dir is not None
    frame = renderer.render(scene, camera=args.camera, hdr=args.hdr_out is not None, aovs=want_aovs)
    # Compositing needs the coverage alpha; otherwise the image is opaque RGB.
    transparent = renderer.background.mode == "transparent"
    out = write_png(args.output, frame.image if transparent else frame.image[..., :3])
    print(f"wrote {out} ({frame.image.shape[1]}x{frame.image.shape[0]})")
    if args.hdr_out is not None:
        assert frame.hdr is not None
        print(f"wrote {write_hdr(args.hdr_out, frame.hdr)} (linear radiance, float32)")
    if want_aovs:
        from froxel.app.aov import write_aovs

        for path in write_aovs(Path(args.aov_dir), frame.aovs):
            print(f"wrote {path}")
    return 0


def cmd_info(args: argparse.Namespace) -> int:
    from froxel.gpu.context import get_context

    info = get_context().describe()
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    for key in ("adapter", "vendor", "backend", "adapter_type", "driver"):
        print(f"{key:>13}: {info[key]}")
    print(f"{'features':>13}: {', '.join(info['features']) or 'none'}")
    print(f"{'limits':>13}:")
    for key, value in info["limits"].items():
        print(f"{'':>15}{key} = {value}")
    return 0


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "render": cmd_render,
    "info": cmd_info,
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="froxel", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    render = sub.add_parser("render", help="render a scene to an image")
    add_render_options(render)
    render.add_argument(
        "-o", "--output", required=True, help="output PNG (RGBA with --background transparent)"
    )
    render.add_argument(
        "--hdr-out",
        metavar="FILE",
        default=None,
        help="also write linear radiance (before exposure and tonemapping) as float32 .npy or .exr",
    )
    render.add_argument(
        "--aov-dir",
        metavar="DIR",
        default=None,
        help="also write depth, position, normal, base_color, metallic, "
        "roughness, occlusion as .npy plus PNG previews",
    )

    info = sub.add_parser("info", help="show the GPU adapter, features and limits")
    info.add_argument("--json", action="store_true")
    info.add_argument("--debug", action="store_true")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return COMMANDS[args.command](args)
    except FroxelError as exc:
        if args.debug:
            raise
        print(f"froxel: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except (ValueError, OSError) as exc:
        if args.debug:
            raise
        print(f"froxel: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("froxel: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
