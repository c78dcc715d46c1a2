"""The ``froxel`` command line: render, view, info (and the commands later issues add)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from froxel.app.scenes import load_scene, pose_scene, size_lights
from froxel.errors import FroxelError

if TYPE_CHECKING:
    from froxel.render import ShadowSettings

EXIT_USAGE = 2


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 640x480, not {text!r}") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError("size must be positive")
    return w, h


def _clusters(text: str) -> tuple[int, int]:
    try:
        tile, slices = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected TILE,SLICES like 32,32, not {text!r}") from None
    return tile, slices


def add_render_options(p: argparse.ArgumentParser) -> None:
    """Options shared by ``render`` and ``view``."""
    from froxel.render import BRDF_MODELS, DIFFUSE_MODELS, TECHNIQUES, TONEMAPPERS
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
    p.add_argument(
        "--lights",
        type=int,
        default=None,
        metavar="N",
        help="builtin:lights with N lights, or N coloured lights scattered over any other scene",
    )
    p.add_argument(
        "--allow-path",
        action="append",
        default=[],
        metavar="DIR",
        help="let the glTF file's URIs read files inside DIR too (repeatable; by default only "
        "its own folder is readable, and remote URIs are always refused)",
    )
    p.add_argument(
        "--clusters",
        type=_clusters,
        default=(32, 32),
        metavar="TILE,SLICES",
        help="froxel grid of clustered techniques: tile size in pixels, depth slices (32,32)",
    )
    p.add_argument(
        "--time",
        type=float,
        default=None,
        metavar="T",
        help="pose the scene at T seconds of its glTF animation (see --animation)",
    )
    p.add_argument(
        "--animation",
        type=int,
        default=None,
        metavar="N",
        help="which glTF animation --time (or the viewer's player) uses (default 0)",
    )
    p.add_argument(
        "--variant",
        default=None,
        metavar="NAME",
        help="the KHR_materials_variants material variant to draw",
    )
    add_shadow_options(p)
    p.add_argument("--debug", action="store_true", help="show Python tracebacks")


def add_shadow_options(p: argparse.ArgumentParser, default: str = "maps") -> None:
    """Shadow options of ``render``, ``view`` and ``bench`` (docs/shadows.md)."""
    from froxel.render import SHADOW_CHOICES

    p.add_argument(
        "--shadows",
        choices=list(SHADOW_CHOICES),
        default=default,
        help=f"shadows of lights: maps (shadow maps), off, or rt (ray-traced; needs the "
        f"ray-tracing feature) (default {default})",
    )
    p.add_argument(
        "--shadow-budget",
        type=int,
        default=64,
        metavar="N",
        help="point and spot lights with shadow maps, the most important on screen; the "
        "others stay unshadowed (default 64)",
    )
    p.add_argument(
        "--shadow-pcf",
        type=int,
        default=3,
        metavar="K",
        help="PCF filter width in taps, odd, 1..9 (default 3)",
    )
    p.add_argument(
        "--shadow-resolution",
        type=int,
        default=None,
        metavar="N",
        help="texels across a cascade and the largest atlas tile, a power of two (default: "
        "twice the image's larger side, cascades at most 2048, tiles at most 1024)",
    )
    p.add_argument(
        "--shadow-cascades",
        type=int,
        default=4,
        metavar="N",
        help="cascades per directional light, 1..4 (default 4)",
    )
    p.add_argument(
        "--shadow-lambda",
        type=float,
        default=0.75,
        metavar="X",
        help="cascade splits: 0 uniform .. 1 logarithmic (default 0.75)",
    )
    p.add_argument(
        "--light-radius",
        type=float,
        default=None,
        metavar="M",
        help="source radius of the scene's point and spot lights in metres: soft shadows "
        "(PCSS) that harden at contact (default: 0, hard)",
    )
    p.add_argument(
        "--light-angle",
        type=float,
        default=None,
        metavar="DEG",
        help="angular radius of the scene's directional lights in degrees, for soft shadows "
        "(default 0; the sky's sun always has its real 0.27)",
    )


def shadow_settings(args: argparse.Namespace) -> ShadowSettings:
    from froxel.render import ShadowSettings

    resolution = args.shadow_resolution
    return ShadowSettings(
        budget=args.shadow_budget,
        pcf=args.shadow_pcf,
        cascade_resolution=resolution,
        local_resolution=None if resolution is None else min(resolution, 1024),
        cascades=args.shadow_cascades,
        split_lambda=args.shadow_lambda,
    )


def _renderer(args: argparse.Namespace) -> object:
    from froxel.render import ClusterOptions, Renderer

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
        clusters=ClusterOptions(tile_size=args.clusters[0], slices=args.clusters[1]),
        shadows=args.shadows,
        shadow_settings=shadow_settings(args),
    )


def cmd_render(args: argparse.Namespace) -> int:
    from froxel.io import write_hdr, write_png
    from froxel.render import Renderer

    renderer = _renderer(args)
    scene = load_scene(args.scene, args.lights, args.allow_path)
    pose_scene(scene, args.time, args.animation, args.variant)
    size_lights(scene, args.light_radius, args.light_angle)
    assert isinstance(renderer, Renderer)
    want_aovs = args.aov_dir is not None
    frame = renderer.render(
        scene,
        camera=args.camera,
        hdr=args.hdr_out is not None,
        aovs=want_aovs,
        debug=args.debug_views is not None,
    )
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
    if args.debug_views is not None:
        from froxel.app.aov import write_debug_views

        written = write_debug_views(Path(args.debug_views), frame.debug)
        for path in written:
            print(f"wrote {path}")
        if "light_count" in frame.debug:
            peak = int(frame.debug["light_count"].max())
            print(f"light_count.png: black = 0 lights, red = {peak} lights per pixel")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    from froxel.app.viewer import ViewerOptions, run_window
    from froxel.render import Renderer

    if args.frames is not None and args.frames < 1:
        raise ValueError(f"--frames must be at least 1, not {args.frames}")
    renderer = _renderer(args)
    assert isinstance(renderer, Renderer)
    options = ViewerOptions(
        camera=args.camera,
        frames=args.frames,
        screenshot=None if args.screenshot is None else Path(args.screenshot),
        hdr_screenshot=args.hdr_screenshot,
        animation=args.animation or 0,
        time=args.time or 0.0,
        variant=args.variant,
    )
    return run_window(
        args.scene,
        renderer,
        options,
        vsync=not args.no_vsync,
        lights=args.lights,
        allow_paths=args.allow_path,
        light_sizes=(args.light_radius, args.light_angle),
    )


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


def _int_list(text: str) -> list[int]:
    try:
        return [int(v) for v in text.split(",") if v]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers like 1,64,1024, not {text!r}") from None


def cmd_bench(args: argparse.Namespace) -> int:
    from froxel.app.bench import format_table, run_bench, to_json
    from froxel.io import write_json

    if args.ibl:
        from froxel.render import benchmark_precompute

        ms = benchmark_precompute(args.ibl_map, cube_size=512, irradiance_size=64)
        if args.json:
            write_json(args.json, {"ibl_precompute_ms": ms})
        print(
            "IBL precomputation, median GPU ms (2k x 1k map -> 512^2 prefiltered cube with "
            "all mips, 64^2 irradiance):"
        )
        for stage, value in ms.items():
            print(f"  {stage:<18}{value:9.3f}")
        return 0
    if args.shadow_cases:
        from dataclasses import asdict

        from froxel.app.bench import format_shadow_table, run_shadow_bench

        shadow_results, meta = run_shadow_bench(
            args.size, frames=args.frames, warmup=args.warmup, max_seconds=args.max_seconds
        )
        if args.json:
            write_json(
                args.json, {"meta": meta, "shadow_cases": [asdict(r) for r in shadow_results]}
            )
        print(format_shadow_table(shadow_results, meta))
        return 0
    techniques = [t.strip() for t in args.techniques.split(",") if t.strip()]
    results, meta = run_bench(
        args.scene,
        techniques,
        args.lights,
        args.size,
        frames=args.frames,
        warmup=args.warmup,
        animate=args.animate,
        max_seconds=args.max_seconds,
        shadows=args.shadows,
    )
    if args.json:
        write_json(args.json, to_json(results, meta))
    print(format_table(results, meta))
    return 0


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "render": cmd_render,
    "view": cmd_view,
    "info": cmd_info,
    "bench": cmd_bench,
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
        "roughness, occlusion, shadow as .npy plus PNG previews",
    )
    render.add_argument(
        "--debug-views",
        metavar="DIR",
        default=None,
        help="also write the technique's G-buffer layers (deferred techniques), "
        "light-count heat map (tiled/clustered) and the shadow cascades as PNGs",
    )

    from froxel.render import TECHNIQUES

    bench = sub.add_parser("bench", help="time every technique x light count on the GPU")
    bench.add_argument("--scene", default="builtin:lights")
    bench.add_argument("--techniques", default=",".join(TECHNIQUES))
    bench.add_argument("--lights", type=_int_list, default=[1, 64, 1024, 16384, 65536])
    bench.add_argument("--size", type=_size, default=(1920, 1080), metavar="WxH")
    bench.add_argument("--frames", type=int, default=60)
    bench.add_argument("--warmup", type=int, default=10)
    bench.add_argument("--animate", action="store_true", help="move the lights every frame")
    bench.add_argument(
        "--max-seconds",
        type=float,
        default=30.0,
        help="stop measuring a combination after this long (>= 3 frames)",
    )
    bench.add_argument("--json", metavar="FILE", default=None)
    bench.add_argument(
        "--ibl", action="store_true", help="time the image-based-lighting precomputation instead"
    )
    bench.add_argument(
        "--shadows",
        choices=["off", "maps"],
        default="off",
        help="shadow maps in the technique x lights runs (default off, comparable with "
        "earlier results)",
    )
    bench.add_argument(
        "--shadow-cases",
        action="store_true",
        help="time the shadow cases instead: the sun's 4 cascades of 2048^2 and 64 shadowed "
        "point lights (caching off and on), builtin:lights at 1024 lights with shadows",
    )
    bench.add_argument(
        "--ibl-map",
        metavar="FILE",
        default=None,
        help="equirect .hdr/.exr for --ibl (default: a synthetic 2048x1024 map)",
    )
    bench.add_argument("--debug", action="store_true")

    view = sub.add_parser("view", help="open a window and render the scene interactively")
    add_render_options(view)
    view.add_argument("--no-vsync", action="store_true", help="render as fast as possible")
    view.add_argument(
        "--frames",
        type=int,
        default=None,
        metavar="N",
        help="close after N frames (for tests and scripts)",
    )
    view.add_argument(
        "--screenshot",
        metavar="FILE",
        default=None,
        help="where F12 / P save the shown image (PNG, without the overlay); with --frames, "
        "the last frame is saved there",
    )
    view.add_argument(
        "--hdr-screenshot",
        action="store_true",
        help="save linear radiance (float32 .npy, same name) with every screenshot",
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
