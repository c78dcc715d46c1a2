"""The ``froxel`` command line: render, view, batch, bench, info.

Every option is checked before any work starts (app/validate.py for values, app/outputs.py
for output paths); errors are one line ``froxel: error: ...`` with the exit status of their
kind (docs/robustness.md), warnings one line ``froxel: warning: ...`` each, once.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Any, NoReturn

from froxel.app import validate
from froxel.app.scenes import load_scene, pose_scene, size_lights
from froxel.errors import FroxelError, UsageError

if TYPE_CHECKING:
    from froxel.render import ShadowSettings

EXIT_USAGE = 2


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors and option defaults in --help."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class HelpFormatter(argparse.HelpFormatter):
    """Appends "(default: X)" to options that have a default their help does not state."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        # Identity, not ==: 0.0 == False would hide a default of 0.
        nothing = default is None or default is False or default is argparse.SUPPRESS
        if "default" in text or nothing or default == [] or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)" if text else "(default: %(default)s)"


def _spec(parse: Callable[[str], Any]) -> Callable[[str], Any]:
    """An argparse type from a spec parser: its ValueError message becomes the error."""

    def convert(text: str) -> Any:
        try:
            return parse(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = "spec"
    return convert


def add_gpu_options(p: argparse.ArgumentParser) -> None:
    """--backend and --adapter, for every command that uses the GPU."""
    from froxel.gpu.context import BACKENDS

    p.add_argument(
        "--backend",
        choices=list(BACKENDS),
        default=None,
        help="use an adapter of this wgpu backend (froxel renders with vulkan, metal or d3d12; "
        "gl adapters are refused)",
    )
    p.add_argument(
        "--adapter",
        default=None,
        metavar="N|NAME",
        help="the N-th adapter `froxel info` lists, or the first whose name contains NAME "
        "(default: $FROXEL_ADAPTER, else the best one)",
    )


def add_camera_options(p: argparse.ArgumentParser) -> None:
    """The camera pipeline's options (docs/camera.md), shared by ``render`` and ``view``."""
    from froxel.render import AA_MODES, AGX_LOOKS
    from froxel.render.renderer import AO_RADIUS_RANGE, EXPOSURE_COMPENSATION_RANGE

    p.add_argument(
        "--aa",
        choices=list(AA_MODES),
        default=None,
        help="antialiasing (default: render: --spp jittered frames; view: taa); none gives the "
        "single-sample image aligned with the AOVs",
    )
    p.add_argument(
        "--msaa",
        type=validate.integer(2, 8),
        choices=[2, 4, 8],
        default=4,
        metavar="N",
        help="samples per pixel of --aa msaa: 2, 4 or 8 (forward techniques)",
    )
    p.add_argument(
        "--bloom",
        type=validate.real(0.0, 1.0),
        nargs="?",
        const=0.04,
        default=0.0,
        metavar="STRENGTH",
        help="energy-conserving bloom mixed in at STRENGTH, 0..1 (0.04 when given alone; "
        "default 0: off)",
    )
    lo, hi = EXPOSURE_COMPENSATION_RANGE
    p.add_argument(
        "--exposure-compensation",
        type=validate.real(lo, hi),
        default=0.0,
        metavar="EV",
        help=f"with --exposure auto: brighten (> 0) or darken the metered exposure by EV stops, "
        f"{lo:g}..{hi:g}",
    )
    p.add_argument(
        "--look",
        choices=list(AGX_LOOKS),
        default="base",
        help="the look of --tonemap agx",
    )
    p.add_argument(
        "--lut",
        default=None,
        metavar="FILE.cube",
        help="colour-grading 3D LUT applied to the display image (Adobe/Resolve .cube, "
        "LUT_3D_SIZE 2..256, a regular file of at most 1 GiB)",
    )
    lo, hi = AO_RADIUS_RANGE
    p.add_argument(
        "--ao-radius",
        type=validate.real(lo, hi),
        default=0.5,
        metavar="M",
        help=f"distance within which --ao gtao and rt count occluders, scene units {lo:g}..{hi:g}",
    )


def samples_per_pixel(args: argparse.Namespace) -> int | None:
    """The --spp of ``render``: the path tracer's samples per pixel (None: the renderer's
    default), or the jittered frames a raster technique averages (default 4 with the default
    --aa, 16 TAA frames with taa, 1 with fxaa, smaa or msaa; --aa none takes only 1)."""
    spp: int | None = args.spp
    if args.technique == "pathtrace":
        return spp
    if args.aa == "none":
        if spp not in (None, 1):
            raise UsageError("--aa none is the single-sample image: it takes no --spp")
        return 1
    if spp is not None:
        return spp
    return {None: 4, "taa": 16}.get(args.aa, 1)


def add_render_options(p: argparse.ArgumentParser) -> None:
    """Options shared by ``render`` and ``view``."""
    from froxel.render import (
        AO_MODES,
        BRDF_MODELS,
        DIFFUSE_MODELS,
        EFFECT_MODES,
        EXPOSURE_RANGE,
        TECHNIQUES,
        TONEMAPPERS,
        TRANSPARENCY_MODES,
    )
    from froxel.scene.environment import Background, Environment

    p.add_argument("scene", help="a .gltf or .glb file, or builtin:NAME (spheres, cornell, ...)")
    p.add_argument(
        "--size",
        type=validate.size,
        default="640x480",
        metavar="WxH",
        help=f"image size, each side 1..{validate.MAX_SIDE}",
    )
    p.add_argument(
        "--technique", choices=list(TECHNIQUES), default="forward", help="lighting technique"
    )
    p.add_argument(
        "--brdf", choices=list(BRDF_MODELS), default="gltf-ms", help="BRDF model (docs/shading.md)"
    )
    p.add_argument(
        "--diffuse", choices=list(DIFFUSE_MODELS), default="lambert", help="diffuse lobe"
    )
    lo, hi = EXPOSURE_RANGE
    p.add_argument(
        "--exposure",
        type=validate.real_or("auto", lo, hi, what="an EV100"),
        default=0.0,
        metavar="EV|auto",
        help=f"EV100 in {lo:g}..{hi:g}: the image is scaled by 1 / (1.2 * 2^EV); auto: metered "
        "from a luminance histogram, adapting over time in the viewer",
    )
    p.add_argument("--tonemap", choices=list(TONEMAPPERS), default="aces", help="tonemapping curve")
    p.add_argument(
        "--camera",
        type=validate.integer(0, 1 << 20),
        default=None,
        metavar="N",
        help="the scene's N-th glTF camera, from 0 (default: the first, else auto framing)",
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
        type=validate.real(0.0, 1e6),
        default=1.0,
        metavar="X",
        help="scale of the environment's radiance (and the sky's sun), 0..1e6",
    )
    p.add_argument(
        "--env-rotation",
        type=validate.real(-360.0, 360.0),
        default=0.0,
        metavar="DEG",
        help="turn the environment about +Y by DEG degrees, -360..360",
    )
    p.add_argument(
        "--background",
        type=_spec(Background.parse),
        default=Background(),
        metavar="MODE",
        help=f"{Background.SPEC_HELP}: what shows where no surface is (default: env)",
    )
    p.add_argument(
        "--lights",
        type=validate.integer(0, validate.MAX_LIGHTS),
        default=None,
        metavar="N",
        help="builtin:lights with N lights, or N coloured lights scattered over any other "
        f"scene (0..{validate.MAX_LIGHTS})",
    )
    add_objects_option(p)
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
        type=validate.clusters,
        default="32,32",
        metavar="TILE,SLICES",
        help="froxel grid of clustered techniques: tile size 4..4096 pixels, 1..256 depth slices",
    )
    p.add_argument(
        "--transparency",
        choices=list(TRANSPARENCY_MODES),
        default="sorted",
        help="how alpha-blended and transmissive surfaces composite: sorted back to front per "
        "object, oit (weighted blended), exact (per-pixel sorted lists)",
    )
    p.add_argument(
        "--sort-triangles",
        action="store_true",
        help="sorted transparency: also sort each mesh's triangles back to front",
    )
    p.add_argument(
        "--transparency-nodes",
        type=validate.integer(1, 64),
        default=4,
        metavar="N",
        help="exact transparency: fragment nodes per pixel of the frame, 1..64 (beyond them "
        "fragments blend order-independently)",
    )
    p.add_argument(
        "--time",
        type=validate.real(-1e6, 1e6),
        default=None,
        metavar="T",
        help="pose the scene at T seconds of its glTF animation (see --animation)",
    )
    p.add_argument(
        "--animation",
        type=validate.integer(0, 1 << 20),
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
    p.add_argument(
        "--spp",
        type=validate.integer(1, 1 << 20),
        default=None,
        metavar="N",
        help="samples per pixel of `render`: pathtrace's paths (default 64; the viewer "
        "accumulates while still); raster techniques average N jittered frames into an exact "
        "supersampled image (default 4; 1 with --aa fxaa, smaa or msaa, 16 frames with taa)",
    )
    p.add_argument(
        "--max-bounces",
        type=validate.integer(1, 64),
        default=8,
        metavar="N",
        help="pathtrace: surface scatterings per path (1 = direct light only)",
    )
    add_shadow_options(p)
    p.add_argument(
        "--ao",
        choices=list(AO_MODES),
        default="off",
        help="ambient occlusion of the indirect light: gtao (screen space, docs/camera.md) or "
        "rt (ray traced)",
    )
    p.add_argument(
        "--reflections",
        choices=list(EFFECT_MODES),
        default="off",
        help="rt: ray-traced reflections on smooth surfaces (IBL above roughness 0.4)",
    )
    p.add_argument(
        "--gi",
        choices=list(EFFECT_MODES),
        default="off",
        help="rt: one-bounce ray-traced diffuse global illumination",
    )
    p.add_argument(
        "--denoise",
        choices=["on", "off"],
        default="on",
        help="temporal + a-trous filtering of the ray-traced effects",
    )
    add_scale_options(p)
    add_camera_options(p)
    add_gpu_options(p)
    p.add_argument("--debug", action="store_true", help="show Python tracebacks")


def add_shadow_options(p: argparse.ArgumentParser, default: str = "maps") -> None:
    """Shadow options of ``render``, ``view`` and ``bench`` (docs/shadows.md)."""
    from froxel.render import SHADOW_MODES

    p.add_argument(
        "--shadows",
        choices=list(SHADOW_MODES),
        default=default,
        help="shadows of lights: maps (shadow maps, PCSS for lights with a source radius), "
        "off, or rt (ray-traced against the scene's BVH, soft for lights with a source radius "
        "and the sun)",
    )
    p.add_argument(
        "--shadow-budget",
        type=validate.integer(0, 4096),
        default=64,
        metavar="N",
        help="point and spot lights with shadow maps, 0..4096, the most important on screen; "
        "the others stay unshadowed",
    )
    p.add_argument(
        "--shadow-pcf",
        type=validate.odd(1, 9),
        default=3,
        metavar="K",
        help="PCF filter width in taps, odd, 1..9",
    )
    p.add_argument(
        "--shadow-resolution",
        type=validate.power_of_two(32, 8192),
        default=None,
        metavar="N",
        help="texels across a cascade and the largest atlas tile, a power of two in 32..8192 "
        "(default: "
        "twice the image's larger side, cascades at most 2048, tiles at most 1024)",
    )
    p.add_argument(
        "--shadow-cascades",
        type=validate.integer(1, 4),
        default=4,
        metavar="N",
        help="cascades per directional light, 1..4",
    )
    p.add_argument(
        "--shadow-lambda",
        type=validate.real(0.0, 1.0),
        default=0.75,
        metavar="X",
        help="cascade splits: 0 uniform .. 1 logarithmic",
    )
    p.add_argument(
        "--light-radius",
        type=validate.real(0.0, 1000.0),
        default=None,
        metavar="M",
        help="source radius of the scene's point and spot lights in metres, 0..1000: soft "
        "shadows that harden at contact (default: 0, hard)",
    )
    p.add_argument(
        "--light-angle",
        type=validate.real(0.0, 20.0),
        default=None,
        metavar="DEG",
        help="angular radius of the scene's directional lights in degrees, 0..20, for soft "
        "shadows (default 0; the sky's sun always has its real 0.27)",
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
    add_memory_budget(p)


def add_objects_option(p: argparse.ArgumentParser) -> None:
    from froxel.scene.city import MAX_OBJECTS, MIN_OBJECTS

    p.add_argument(
        "--objects",
        type=validate.integer(MIN_OBJECTS, MAX_OBJECTS),
        default=None,
        metavar="N",
        help=f"builtin:city with about N mesh instances, {MIN_OBJECTS}..{MAX_OBJECTS:,} "
        "(default 10,000)",
    )


def add_memory_budget(p: argparse.ArgumentParser) -> None:
    lo, hi = validate.MEMORY_BUDGET
    p.add_argument(
        "--memory-budget",
        type=validate.byte_size(lo, hi),
        default=None,
        metavar="SIZE",
        help=f"GPU memory a scene's upload may take, e.g. 4GiB, {validate.byte_span(lo, hi)} "
        "(default: the adapter's limits)",
    )


def add_scene_size_options(p: argparse.ArgumentParser) -> None:
    """--lights and --objects of commands that load a scene without rendering it."""
    p.add_argument(
        "--lights",
        type=validate.integer(0, validate.MAX_LIGHTS),
        default=None,
        metavar="N",
        help=f"as for render: builtin:lights with N lights, 0..{validate.MAX_LIGHTS}",
    )
    add_objects_option(p)


def environment(args: argparse.Namespace) -> object:
    """The --env spec as an Environment; a bad spec is a usage error naming the option."""
    from froxel.scene.environment import Environment

    try:
        return Environment.parse(args.env)
    except ValueError as exc:
        raise UsageError(f"--env {args.env}: {exc}") from None


def read_lut(args: argparse.Namespace) -> object | None:
    """The --lut file, read before any other work: a malformed or hostile file is one line
    naming it and the line (docs/camera.md)."""
    from froxel.scene.color_lut import read_cube

    return None if args.lut is None else read_cube(args.lut)


def _renderer(
    args: argparse.Namespace,
    env: object | None = None,
    lut: object | None = None,
    *,
    aa: str,
    spp: int | None = None,
) -> object:
    from froxel.render import ClusterOptions, Renderer
    from froxel.scene.color_lut import ColorLut
    from froxel.scene.environment import Environment

    spec = env if env is not None else environment(args)
    assert isinstance(spec, Environment)
    grading = lut if lut is not None else read_lut(args)
    assert grading is None or isinstance(grading, ColorLut)
    return Renderer(
        size=args.size,
        technique=args.technique,
        brdf=args.brdf,
        diffuse=args.diffuse,
        tonemap=args.tonemap,
        exposure=args.exposure,
        aa=aa,
        msaa_samples=args.msaa,
        bloom=args.bloom,
        exposure_compensation=args.exposure_compensation,
        look=args.look,
        color_lut=grading,
        ao_radius=args.ao_radius,
        default_light=args.default_light,
        env=spec,
        env_intensity=args.env_intensity,
        env_rotation=args.env_rotation,
        background=args.background,
        clusters=ClusterOptions(tile_size=args.clusters[0], slices=args.clusters[1]),
        transparency=args.transparency,
        sort_triangles=args.sort_triangles,
        transparency_nodes=args.transparency_nodes,
        spp=spp,
        max_bounces=args.max_bounces,
        shadows=args.shadows,
        shadow_settings=shadow_settings(args),
        ao=args.ao,
        reflections=args.reflections,
        gi=args.gi,
        denoise=args.denoise == "on",
        drawing=args.drawing,
        culling=args.culling,
        raster=args.raster,
        memory_budget=args.memory_budget,
    )


def render_outputs(args: argparse.Namespace) -> tuple[Any, Path, Path | None]:
    """Check every output of ``render`` before any work: returns the plan and the -o and
    --hdr-out targets (the folders are checked in it too)."""
    from froxel.app.aov import AOV_FILE_NAMES, DEBUG_VIEW_FILE_NAMES
    from froxel.app.outputs import OutputPlan
    from froxel.io import HDR_FORMATS, IMAGE_FORMATS

    plan = OutputPlan()
    if not args.scene.startswith("builtin:"):
        plan.protect([args.scene], "scene")
    if Path(args.env).suffix.lower() in (".hdr", ".exr"):
        plan.protect([args.env], "environment map")
    if args.lut is not None:
        plan.protect([args.lut], "colour-grading LUT")
    image = plan.file("-o", args.output, tuple(IMAGE_FORMATS))
    if image.suffix.lower() != ".png" and args.background.mode == "transparent":
        raise UsageError(
            f"-o {args.output}: JPEG has no alpha; use .png with a transparent background"
        )
    hdr = None if args.hdr_out is None else plan.file("--hdr-out", args.hdr_out, HDR_FORMATS)
    if args.aov_dir is not None:
        plan.folder("--aov-dir", args.aov_dir, AOV_FILE_NAMES)
    if args.debug_views is not None:
        plan.folder("--debug-views", args.debug_views, DEBUG_VIEW_FILE_NAMES)
    if args.camera_json is not None:
        plan.file("--camera-json", args.camera_json, (".json",))
    return plan, image, hdr


def cmd_render(args: argparse.Namespace) -> int:
    from froxel.app.aov import aov_files, debug_view_files
    from froxel.io import IMAGE_FORMATS, save_hdr, save_json
    from froxel.render import Renderer

    plan, image_path, hdr_path = render_outputs(args)
    spp = samples_per_pixel(args)
    env = environment(args)
    lut = read_lut(args)
    scene = load_scene(args.scene, args.lights, args.allow_path, args.objects)
    plan.protect(scene.inputs, "scene's file")
    pose_scene(scene, args.time, args.animation, args.variant)
    size_lights(scene, args.light_radius, args.light_angle)
    renderer = _renderer(args, env, lut, aa=args.aa or "none", spp=spp)
    assert isinstance(renderer, Renderer)
    frame = renderer.render(
        scene,
        camera=args.camera,
        hdr=hdr_path is not None,
        aovs=args.aov_dir is not None,
        debug=args.debug_views is not None,
    )
    # Compositing needs the coverage alpha; otherwise the image is opaque RGB.
    transparent = renderer.background.mode == "transparent"
    pixels = frame.image if transparent else frame.image[..., :3]
    encode = IMAGE_FORMATS[image_path.suffix.lower()]
    plan.add(image_path, lambda p: encode(p, pixels), args.output)
    notes = {args.output: f" ({frame.image.shape[1]}x{frame.image.shape[0]})"}
    if hdr_path is not None:
        assert frame.hdr is not None
        radiance = frame.hdr
        plan.add(hdr_path, lambda p: save_hdr(p, radiance, hdr_path.suffix), args.hdr_out)
        notes[args.hdr_out] = " (linear radiance, float32)"
    if args.camera_json is not None:
        from froxel.scene.camera import camera_metadata

        metadata = camera_metadata(frame.camera, args.size)
        plan.add(Path(args.camera_json), lambda p: save_json(p, metadata), args.camera_json)
    folders = []
    if args.aov_dir is not None:
        folders.append((args.aov_dir, aov_files(frame.aovs)))
    if args.debug_views is not None:
        folders.append((args.debug_views, debug_view_files(frame.debug)))
    for folder, files in folders:
        for name, write in files.items():
            plan.add(Path(folder) / name, write, str(Path(folder) / name))
    for path in plan.write():
        print(f"wrote {path}{notes.get(path, '')}")
    if args.debug_views is not None and "light_count" in frame.debug:
        peak = int(frame.debug["light_count"].max())
        print(f"light_count.png: black = 0 lights, red = {peak} lights per pixel")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    from froxel.app.outputs import OutputPlan
    from froxel.app.viewer import ViewerOptions, run_window
    from froxel.render import Renderer

    if args.screenshot is not None:
        plan = OutputPlan()
        if not args.scene.startswith("builtin:"):
            plan.protect([args.scene], "scene")
        if args.lut is not None:
            plan.protect([args.lut], "colour-grading LUT")
        plan.file("--screenshot", args.screenshot, (".png",))
        if args.hdr_screenshot:
            plan.file("--screenshot", str(Path(args.screenshot).with_suffix(".npy")), (".npy",))
    # The viewer draws frames (TAA by default), never render()'s supersampled stills.
    renderer = _renderer(args, aa=args.aa or "taa")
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
        light_sizes=(args.light_radius, args.light_angle),
    )


def cmd_info(args: argparse.Namespace) -> int:
    from froxel.cache import cache_dir
    from froxel.gpu.context import describe_adapters, get_context

    if args.scene is not None:
        return _scene_info(args)
    adapters = describe_adapters()
    try:
        chosen: dict[str, Any] | None = get_context().describe()
        error = None
    except FroxelError as exc:
        chosen, error = None, exc
    if args.json:
        print(
            json.dumps(
                {**(chosen or {}), "adapters": adapters, "cache": str(cache_dir())}, indent=2
            )
        )
    else:
        print("adapters (--adapter N):")
        for a in adapters:
            mark = (
                "  (chosen)"
                if chosen
                and a["adapter"] == chosen["adapter"]
                and a["backend"] == chosen["backend"]
                else ""
            )
            if not a["usable"]:
                mark = "  (not usable: froxel needs Vulkan, Metal or D3D12)"
            print(
                f"  {a['index']}: {a['adapter']}, {a['backend']}, {a['adapter_type']}, "
                f"{a['driver']}{mark}"
            )
        if not adapters:
            print("  none")
        if chosen is not None:
            for key in ("adapter", "vendor", "backend", "adapter_type", "driver"):
                print(f"{key:>13}: {chosen[key]}")
            print(f"{'features':>13}: {', '.join(chosen['features']) or 'none'}")
            print(f"{'limits':>13}:")
            for key, value in chosen["limits"].items():
                print(f"{'':>15}{key} = {value}")
        print(f"{'cache':>13}: {cache_dir()}")
    if error is not None:
        raise error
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


def cmd_bench(args: argparse.Namespace) -> int:
    from froxel.app.bench import format_table, run_bench, to_json
    from froxel.app.outputs import OutputPlan
    from froxel.io import write_json

    if args.json:
        plan = OutputPlan()
        if args.ibl_map:
            plan.protect([args.ibl_map], "environment map")
        plan.file("--json", args.json, (".json",))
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
    if args.camera_pipeline:
        from froxel.app.bench import format_camera, run_camera_bench

        stats, sky, meta = run_camera_bench(
            args.scene or "builtin:spheres",
            args.size or (1920, 1080),
            frames=args.frames,
            warmup=args.warmup,
        )
        if args.json:
            write_json(
                args.json,
                {
                    "meta": meta,
                    "configs": {
                        label: {k: v.__dict__ for k, v in s.items()} for label, s in stats.items()
                    },
                    "sky_ms": sky,
                },
            )
        print(format_camera(stats, sky, meta))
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
    if args.shadow_cases:
        from dataclasses import asdict

        from froxel.app.bench import format_shadow_table, run_shadow_bench

        size = args.size or (1920, 1080)
        shadow_results, meta = run_shadow_bench(
            size, frames=args.frames, warmup=args.warmup, max_seconds=args.max_seconds
        )
        if args.json:
            write_json(
                args.json, {"meta": meta, "shadow_cases": [asdict(r) for r in shadow_results]}
            )
        print(format_shadow_table(shadow_results, meta))
        return 0
    if args.rt:
        from froxel.app.bench_rt import format_rt, run_rt_bench

        rt = run_rt_bench(args.size or (1920, 1080), frames=args.frames, triangles=args.triangles)
        if args.json:
            write_json(args.json, {"ray_tracing": rt})
        print(format_rt(rt, args.size or (1920, 1080)))
        return 0
    results, meta = run_bench(
        args.scene or "builtin:lights",
        args.techniques,
        args.lights,
        args.size or (1920, 1080),
        frames=args.frames,
        warmup=args.warmup,
        animate=args.animate,
        max_seconds=args.max_seconds,
        shadows=args.shadows,
        objects=args.objects,
        drawing=args.drawing,
        culling=args.culling,
        raster=args.raster,
        memory_budget=args.memory_budget,
        transparency=args.transparency,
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
    import froxel

    parser = Parser(prog="froxel", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"froxel {froxel.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    render = sub.add_parser("render", help="render a scene to an image")
    add_render_options(render)
    render.add_argument(
        "-o",
        "--output",
        required=True,
        help="output image, .png (RGBA with --background transparent) or .jpg",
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
        help="also write the surface AOVs (depth, distance, position, normals, base colour, "
        "metallic, roughness, occlusion, alpha, uv, velocity, shadow) as float32 .npy plus PNG "
        "previews, and instance / mesh / material / semantic ids as uint32 .npy plus colourised "
        "PNGs",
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
        help="also write the technique's G-buffer layers (deferred techniques), "
        "light-count heat map (tiled/clustered) and the shadow cascades as PNGs",
    )

    from froxel.render import RASTER_TECHNIQUES, SHADOW_MODES, TECHNIQUES, TRANSPARENCY_MODES

    bench = sub.add_parser("bench", help="time every technique x light count on the GPU")
    bench.add_argument(
        "--scene",
        default=None,
        help="builtin:NAME or a glTF file to light (default builtin:lights; builtin:spheres "
        "with --batch)",
    )
    bench.add_argument(
        "--techniques",
        type=validate.names(list(TECHNIQUES), "technique"),
        default=",".join(RASTER_TECHNIQUES),
        metavar="A,B,...",
        help="comma-separated lighting techniques",
    )
    bench.add_argument(
        "--lights",
        type=validate.integers(0, validate.MAX_LIGHTS),
        default="1,64,1024,16384,65536",
        metavar="N,N,...",
        help=f"light counts to measure, each 0..{validate.MAX_LIGHTS}",
    )
    bench.add_argument(
        "--size",
        type=validate.size,
        default=None,
        metavar="WxH",
        help="image size; --batch uses 640x480 unless given (default: 1920x1080)",
    )
    bench.add_argument(
        "--frames",
        type=validate.integer(1, 100_000),
        default=60,
        help="measured frames per combination, 1..100000",
    )
    bench.add_argument(
        "--warmup",
        type=validate.integer(0, 10_000),
        default=10,
        help="unmeasured frames first, 0..10000",
    )
    bench.add_argument(
        "--animate",
        action="store_true",
        help="move the lights and play the scene's glTF animation every frame (builtin:skinned: "
        "skins and morph targets)",
    )
    add_objects_option(bench)
    add_scale_options(bench)
    bench.add_argument(
        "--max-seconds",
        type=validate.real(0.001, 86_400.0),
        default=30.0,
        help="stop measuring a combination after this long (>= 3 frames), 0.001..86400",
    )
    bench.add_argument(
        "--json", metavar="FILE", default=None, help="also write the results as JSON here"
    )
    bench.add_argument(
        "--ibl", action="store_true", help="time the image-based-lighting precomputation instead"
    )
    bench.add_argument(
        "--shadows",
        choices=list(SHADOW_MODES),
        default="off",
        help="shadows in the technique x lights runs: maps or rt (default off, comparable "
        "with earlier results)",
    )
    bench.add_argument(
        "--shadow-cases",
        action="store_true",
        help="time the shadow cases instead: the sun's 4 cascades of 2048^2 and 64 shadowed "
        "point lights (caching off and on), builtin:lights at 1024 lights with shadows",
    )
    bench.add_argument(
        "--camera",
        dest="camera_pipeline",
        action="store_true",
        help="time the camera pipeline instead: TAA, bloom, auto-exposure, GTAO, FXAA, SMAA, "
        "MSAA per pass (default builtin:spheres at 1920x1080), and the sky's rebuild",
    )
    bench.add_argument(
        "--ibl-map",
        metavar="FILE",
        default=None,
        help="equirect .hdr/.exr for --ibl (default: a synthetic 2048x1024 map)",
    )
    bench.add_argument(
        "--transparency",
        type=validate.names(list(TRANSPARENCY_MODES), "transparency mode"),
        default="sorted",
        metavar="MODES",
        help="transparency modes to time each technique with, e.g. sorted,oit,exact "
        "(scenes with transparent surfaces such as builtin:glass)",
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
    bench.add_argument(
        "--rt",
        action="store_true",
        help="time ray tracing instead: BVH build/refit, shadow rays, path tracer, denoiser, "
        "the hybrid frame (docs/raytracing.md)",
    )
    bench.add_argument(
        "--triangles",
        type=validate.integer(1, 100_000_000),
        default=1_000_000,
        help="--rt: triangles of the test scene",
    )
    add_gpu_options(bench)
    bench.add_argument("--debug", action="store_true", help="show Python tracebacks")

    from froxel.batch.cli import add_parser as add_batch_parser

    add_batch_parser(sub)

    view = sub.add_parser("view", help="open a window and render the scene interactively")
    add_render_options(view)
    view.add_argument("--no-vsync", action="store_true", help="render as fast as possible")
    view.add_argument(
        "--frames",
        type=validate.integer(1, 1 << 30),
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

    info = sub.add_parser(
        "info",
        help="list the GPU adapters and show the chosen one's features; or, given a scene, its "
        "triangles, draws, materials, textures, GPU memory and load time",
    )
    info.add_argument(
        "scene", nargs="?", default=None, help="a .gltf/.glb file or builtin:NAME (optional)"
    )
    add_scene_size_options(info)
    info.add_argument(
        "--allow-path",
        action="append",
        default=[],
        metavar="DIR",
        help="as for render: let the glTF file's URIs read files inside DIR too",
    )
    add_memory_budget(info)
    info.add_argument("--json", action="store_true", help="print JSON")
    add_gpu_options(info)
    info.add_argument("--debug", action="store_true", help="show Python tracebacks")
    return parser


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: unwinds like KeyboardInterrupt, so output sets remove their
    temporary files on the way out."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _terminate(signum: int, frame: FrameType | None) -> None:
    raise Terminated(signum)


@contextmanager
def _signals() -> Iterator[None]:
    previous = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        for s in previous:
            signal.signal(s, _terminate)
    except ValueError:  # not the main thread: leave signals alone
        previous = {}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


@contextmanager
def _warnings_as_lines() -> Iterator[None]:
    """Warnings print as ``froxel: warning: MESSAGE``, each message once."""
    seen: set[str] = set()

    def show(message: Warning | str, *args: Any, **kwargs: Any) -> None:
        text = str(message).strip()
        text = text.removeprefix("froxel: ")
        if text not in seen:
            seen.add(text)
            print(f"froxel: warning: {text}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = show
        yield


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    with _signals(), _warnings_as_lines():
        try:
            from froxel.gpu.context import choose_adapter

            choose_adapter(getattr(args, "backend", None), getattr(args, "adapter", None))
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
        except Terminated as exc:
            print(f"froxel: terminated by signal {exc.signum}", file=sys.stderr)
            return 128 + exc.signum


if __name__ == "__main__":
    sys.exit(main())
