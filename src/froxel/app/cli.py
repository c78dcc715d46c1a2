"""The ``froxel`` command line: render, view, info (and the commands later issues add)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from froxel.app.scenes import load_scene, pose_scene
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
        "--objects",
        type=int,
        default=None,
        metavar="N",
        help="builtin:city with about N mesh instances (default 10,000)",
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
    add_scale_options(p)
    p.add_argument("--debug", action="store_true", help="show Python tracebacks")


def add_scale_options(p: argparse.ArgumentParser) -> None:
    """How frames are drawn (docs/scale.md); shared by render, view and bench."""
    from froxel.render import CULLING, DRAWING, RASTERS

    p.add_argument(
        "--drawing",
        choices=list(DRAWING),
        default="auto",
        help="indirect: one multi-draw per pipeline state; direct: a draw per draw group "
        "(auto: indirect where the adapter has indirect-first-instance)",
    )
    p.add_argument(
        "--culling",
        choices=list(CULLING),
        default="auto",
        help="GPU instance culling every frame: frustum, or frustum and two-phase depth-pyramid "
        "occlusion (auto: frustum, occlusion for the visibility techniques)",
    )
    p.add_argument(
        "--raster",
        choices=list(RASTERS),
        default="hardware",
        help="how the visibility techniques (and occlusion culling's depth) rasterise: "
        "hardware; compute (the compute rasteriser, 64-bit atomics, large triangles binned into "
        "tiles); hybrid (compute, large triangles by hardware); hardware where the adapter lacks "
        "the atomics",
    )
    p.add_argument(
        "--memory-budget",
        default=None,
        metavar="SIZE",
        help="GPU memory a scene's upload may take, e.g. 4GiB (default: the adapter's limits)",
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
        drawing=args.drawing,
        culling=args.culling,
        raster=args.raster,
        memory_budget=args.memory_budget,
    )


def cmd_render(args: argparse.Namespace) -> int:
    from froxel.io import write_hdr, write_png
    from froxel.render import Renderer

    scene = load_scene(args.scene, args.lights, args.allow_path, args.objects)
    pose_scene(scene, args.time, args.animation, args.variant)
    renderer = _renderer(args)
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
    if args.camera_json is not None:
        from froxel.io import write_json
        from froxel.scene.camera import camera_metadata

        print(f"wrote {write_json(args.camera_json, camera_metadata(frame.camera, args.size))}")
    if args.debug_views is not None:
        from froxel.app.aov import write_debug_views

        written = write_debug_views(Path(args.debug_views), frame.debug)
        if not written:
            print(f"{args.technique} has no G-buffer or light lists to show")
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
        objects=args.objects,
        allow_paths=args.allow_path,
    )


def cmd_info(args: argparse.Namespace) -> int:
    from froxel.gpu.context import get_context

    if args.scene is not None:
        return _scene_info(args)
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


def _scene_info(args: argparse.Namespace) -> int:
    """``froxel info SCENE``: the scene's size on the GPU, and how long loading it took."""
    import time

    from froxel.render import Renderer

    t0 = time.perf_counter()
    scene = load_scene(args.scene, args.lights, args.allow_path, args.objects)
    load_s = time.perf_counter() - t0
    renderer = Renderer(size=(64, 64), memory_budget=args.memory_budget)
    info = renderer.scene_info(scene) | {"scene": args.scene, "load_s": load_s}
    info["adapter"] = renderer.gpu.name
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    memory = info["gpu_bytes"]
    rows = [
        ("scene", f"{args.scene} ({info['name'] or 'unnamed'}) on {info['adapter']}"),
        ("loaded in", f"{load_s:.2f} s"),
        ("uploaded in", f"{info['upload_s']:.2f} s"),
        ("nodes", f"{info['nodes']:,}"),
        ("instances", f"{info['instances']:,} (mesh nodes x primitives)"),
        ("triangles", f"{info['triangles']:,} drawn, {info['stored_triangles']:,} stored"),
        ("vertices", f"{info['vertices']:,} stored"),
        (
            "draws",
            f"{info['draw_groups']:,} draw groups ({info['instanced_groups']:,} instanced), "
            f"{info['pipeline_states']} pipeline state(s): {info['draw_calls']:,} draw "
            "call(s) per raster pass",
        ),
        ("materials", f"{info['materials']:,}"),
        ("textures", f"{info['textures']:,} in {info['texture_arrays']} texture array(s)"),
        ("lights", f"{info['lights']:,}"),
        (
            "GPU memory",
            ", ".join(f"{k} {v / 1e6:.1f} MB" for k, v in memory.items())
            + f"; total {sum(memory.values()) / 1e6:.1f} MB",
        ),
    ]
    for key, value in rows:
        print(f"{key:>13}: {value}")
    return 0


def _int_list(text: str) -> list[int]:
    try:
        return [int(v) for v in text.split(",") if v]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers like 1,64,1024, not {text!r}") from None


def cmd_bench(args: argparse.Namespace) -> int:
    from froxel.app.bench import format_table, run_bench, to_json
    from froxel.io import write_json

    if args.batch:
        from froxel.app.bench import format_batch, run_batch_bench

        scene, size = args.scene or "builtin:spheres", args.size or (640, 480)
        pyrender = None if args.pyrender_python is None else Path(args.pyrender_python)
        rates, meta = run_batch_bench(scene, size, frames=args.frames, pyrender_python=pyrender)
        if args.json:
            write_json(
                args.json, {"meta": meta, "rates": [r.__dict__ | {"fps": r.fps} for r in rates]}
            )
        print(format_batch(rates, meta))
        return 0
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
    techniques = [t.strip() for t in args.techniques.split(",") if t.strip()]
    results, meta = run_bench(
        args.scene or "builtin:lights",
        techniques,
        args.lights,
        args.size or (1920, 1080),
        frames=args.frames,
        warmup=args.warmup,
        animate=args.animate,
        max_seconds=args.max_seconds,
        objects=args.objects,
        drawing=args.drawing,
        culling=args.culling,
        raster=args.raster,
        memory_budget=args.memory_budget,
    )
    if args.json:
        write_json(args.json, to_json(results, meta))
    print(format_table(results, meta))
    return 0


def cmd_batch(args: argparse.Namespace) -> int:
    from froxel.batch.cli import cmd_batch as run

    return run(args)


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "render": cmd_render,
    "batch": cmd_batch,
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
        "roughness, occlusion as .npy plus PNG previews",
    )
    render.add_argument(
        "--camera-json",
        metavar="FILE",
        default=None,
        help="also write the camera: K, size, near/far, poses in OpenCV and OpenGL axes "
        "(docs/data.md)",
    )
    render.add_argument(
        "--debug-views",
        metavar="DIR",
        default=None,
        help="also write the technique's G-buffer layers (deferred techniques) and "
        "light-count heat map (tiled/clustered) as PNGs",
    )

    from froxel.render import TECHNIQUES

    bench = sub.add_parser("bench", help="time every technique x light count on the GPU")
    bench.add_argument(
        "--scene", default=None, help="builtin:lights (builtin:spheres with --batch), or a glTF"
    )
    bench.add_argument("--techniques", default=",".join(TECHNIQUES))
    bench.add_argument("--lights", type=_int_list, default=[1, 64, 1024, 16384, 65536])
    bench.add_argument(
        "--size", type=_size, default=None, metavar="WxH", help="1920x1080 (640x480 with --batch)"
    )
    bench.add_argument("--frames", type=int, default=60)
    bench.add_argument("--warmup", type=int, default=10)
    bench.add_argument("--animate", action="store_true", help="move the lights every frame")
    bench.add_argument(
        "--objects", type=int, default=None, metavar="N", help="builtin:city's mesh instances"
    )
    add_scale_options(bench)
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
        "--ibl-map",
        metavar="FILE",
        default=None,
        help="equirect .hdr/.exr for --ibl (default: a synthetic 2048x1024 map)",
    )
    bench.add_argument(
        "--batch",
        action="store_true",
        help="frames/s of colour + depth with readback (default builtin:spheres at 640x480): "
        "froxel.batch's pipeline, one frame at a time, and pyrender on the same scene",
    )
    bench.add_argument(
        "--pyrender-python",
        metavar="PYTHON",
        default=None,
        help="with --batch: the interpreter that has pyrender "
        "(default benchmarks/.venv-pyrender/bin/python, made by benchmarks/pyrender_env.sh)",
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

    from froxel.batch.cli import add_parser as add_batch_parser

    add_batch_parser(sub)

    info = sub.add_parser(
        "info",
        help="show the GPU adapter, features and limits; or, given a scene, its triangles, "
        "draws, materials, textures, GPU memory and load time",
    )
    info.add_argument("scene", nargs="?", default=None, help="a .gltf/.glb file or builtin:NAME")
    info.add_argument("--lights", type=int, default=None, metavar="N", help="as for render")
    info.add_argument("--objects", type=int, default=None, metavar="N", help="as for render")
    info.add_argument("--allow-path", action="append", default=[], metavar="DIR")
    info.add_argument("--memory-budget", default=None, metavar="SIZE", help="as for render")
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
